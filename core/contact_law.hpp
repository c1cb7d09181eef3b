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
  template <class Real>
  SHEARFLOW_ALWAYS_INLINE static Real energy(Real r, Real s) {
    const Real overlap = Real(1.0) - r / s;
    return Real(0.5) * overlap * overlap;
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

// The geometry of one overlapping pair i, j, shared by the normal and tangential parts
// of the contact law: r_ij = r_i - r_j (minimum image), r = |r_ij| < s, n = r_ij / r and
// t = (-n_y, n_x), the normal turned by +90 degrees.
struct ContactGeometry {
  double dx, dy;  // r_ij
  double r;
  double nx, ny;  // n
  double s;       // contact distance (sigma_i + sigma_j) / 2
};

// Dynamic friction: a tangential damping force at each contact,
//   F_t,i = -b_t v_t t (on i; +b_t v_t t on j),
//   v_t = (v_i - v_j) . t - (R_i omega_i + R_j omega_j),
// the tangential relative velocity of the contact points (omega about z, R = sigma / 2),
// acting at the centre of the overlap, a_i = R_i - (s - r) / 2 from the centre of i, so
// that the torques are tau_i = -a_i F_t and tau_j = -a_j F_t (F_t = -b_t v_t, the force on
// i along t). This is LAMMPS' pair granular 'tangential
// linear_nohistory' with 'damping velocity' (eta_t = x_gamma_t eta_n = b_t) and no Coulomb
// limit: the same v_t (with R_i) and the same lever arms, which sum to r, so that orbital
// plus spin angular momentum is conserved exactly. Unit masses: a disk of diameter sigma has
// moment of inertia sigma^2 / 8 (uniform disk, m sigma^2 / 8).
struct TangentialDampedContact {
  double b_t = 0.0;

  SHEARFLOW_ALWAYS_INLINE static double tangential_velocity(const ContactGeometry& contact,
                                                            double dvx, double dvy, double radius_i,
                                                            double omega_i, double radius_j,
                                                            double omega_j) {
    return -dvx * contact.ny + dvy * contact.nx - (radius_i * omega_i + radius_j * omega_j);
  }
  // Component along t of the force on i.
  SHEARFLOW_ALWAYS_INLINE double force(double tangential_velocity) const {
    return -b_t * tangential_velocity;
  }
  // Distance from a centre of radius `radius` to the contact point.
  SHEARFLOW_ALWAYS_INLINE static double lever_arm(const ContactGeometry& contact, double radius) {
    return radius - 0.5 * (contact.s - contact.r);
  }

  // The force on i (j gets the opposite) and the torques on i and j of one touching pair:
  // relative velocity (dvx, dvy) = v_i - v_j, radii and angular velocities. The planar
  // and the Couette force loops both apply this.
  struct PairTangential {
    double fx, fy;              // f_t t on i
    double torque_i, torque_j;  // -a_i f_t, -a_j f_t
  };
  SHEARFLOW_ALWAYS_INLINE PairTangential pair(const ContactGeometry& contact, double dvx,
                                              double dvy, double radius_i, double omega_i,
                                              double radius_j, double omega_j) const {
    const double f_t =
        force(tangential_velocity(contact, dvx, dvy, radius_i, omega_i, radius_j, omega_j));
    return {-f_t * contact.ny, f_t * contact.nx,  // f_t t, t = (-n_y, n_x)
            -(lever_arm(contact, radius_i) * f_t), -(lever_arm(contact, radius_j) * f_t)};
  }
};

// Moment of inertia of a uniform disk of unit mass and diameter sigma: sigma^2 / 8.
SHEARFLOW_ALWAYS_INLINE double disk_moment_of_inertia(double diameter) {
  return 0.125 * diameter * diameter;
}

}  // namespace shearflow
