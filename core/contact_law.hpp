#pragma once

#include <cmath>

// Inlined everywhere, also without optimisation: the SIMD kernels' translation units
// are compiled for wider instruction sets and must not emit out-of-line copies of
// these functions that the linker could pick for the scalar code.
#if defined(__GNUC__) || defined(__clang__)
#define SHEARFLOW_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define SHEARFLOW_ALWAYS_INLINE inline
#endif

namespace shearflow {

// The force of one touching pair on its first particle i (the second, j, gets the
// opposite), and its parts along n = (r_i - r_j) / r for the observables.
template <class Real>
struct PairForce {
  Real fx, fy;   // F_ij
  Real spring;   // Eq. (1) magnitude along n, repulsive positive
  Real damping;  // Eq. (2) magnitude along n
  Real r, ny;    // the distance and n_y
};

// The paper's contact law for one overlapping pair, Eqs. (1)-(2):
//   V = (1/2) (1 - r/s)^2,  F_spring = -dV/dr = (1 - r/s) / s  (stiffness 1/s^2),
//   F_damp = -b_n [(v_i - v_j) . n] n.
// Units: epsilon = 1, m = 1, small diameter = 1.
struct HarmonicDampedContact {
  double b_n = 0.0;

  // Stiffness of the pair: eps / s^2.
  SHEARFLOW_ALWAYS_INLINE static double stiffness(double s) { return 1.0 / (s * s); }
  // Spring force magnitude along n (repulsive positive) at separation r < s:
  // (1 - r/s)/s = (s - r) * stiffness.
  template <class Real>
  SHEARFLOW_ALWAYS_INLINE static Real spring_force(Real r, Real s, Real stiffness) {
    return (s - r) * stiffness;
  }
  SHEARFLOW_ALWAYS_INLINE static double energy(double r, double s) {
    const double overlap = 1.0 - r / s;
    return 0.5 * overlap * overlap;
  }
  // Damping force along n for normal relative velocity v_n = (v_i - v_j) . n.
  template <class Real>
  SHEARFLOW_ALWAYS_INLINE Real damping_force(Real normal_velocity) const {
    return Real(-b_n) * normal_velocity;
  }

  // Eqs. (1)-(2) on a touching pair: separation (dx, dy) = r_i - r_j, contact
  // distance s_ij, its stiffness, relative velocity (dvx, dvy) = v_i - v_j. Real is
  // double, or a SIMD vector of pairs (core/pair_kernel_*.cpp) with the same
  // operators: the scalar and SIMD force loops share this one definition, and with
  // the same operations in the same order (sqrt and division correctly rounded, no
  // FMA contraction) they agree to the bit.
  template <class Real>
  SHEARFLOW_ALWAYS_INLINE PairForce<Real> force(Real dx, Real dy, Real s, Real stiffness, Real dvx,
                                                Real dvy) const {
    using std::sqrt;
    const Real r = sqrt(dx * dx + dy * dy);
    const Real inv_r = Real(1.0) / r;
    const Real nx = dx * inv_r;
    const Real ny = dy * inv_r;
    const Real spring = spring_force(r, s, stiffness);
    const Real damping = damping_force(dvx * nx + dvy * ny);
    const Real magnitude = spring + damping;
    return {magnitude * nx, magnitude * ny, spring, damping, r, ny};
  }
};

}  // namespace shearflow
