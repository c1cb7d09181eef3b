#include "force_compute.hpp"

#include <algorithm>
#include <cmath>

namespace shearflow {

namespace {

// The pair loop over pairs [begin, end). kShifted: the pairs cross a periodic edge
// and carry an image shift. kObserve: also sum what the observables need.
template <bool kObserve, bool kShifted>
void pair_loop(ParticleSystem& system, const NeighborList& list, const HarmonicDampedContact& law,
               std::size_t begin, std::size_t end, PairObservables& observed) {
  double* __restrict fx = system.fx.data();
  double* __restrict fy = system.fy.data();
  const double* __restrict x = system.x.data();
  const double* __restrict y = system.y.data();
  const double* __restrict vx = system.vx.data();
  const double* __restrict vy = system.vy.data();
  const std::int32_t* __restrict first = list.first.data();
  const std::int32_t* __restrict second = list.second.data();
  const double* __restrict shift_x = list.shift_x.data();
  const double* __restrict shift_y = list.shift_y.data();
  const double* __restrict sigma = list.sigma.data();
  const double* __restrict stiffness = list.stiffness.data();

  for (std::size_t p = begin; p < end; ++p) {
    const int i = first[p];
    const int j = second[p];
    double dx = x[i] - x[j];
    double dy = y[i] - y[j];
    if constexpr (kShifted) {
      dx += shift_x[p];
      dy += shift_y[p];
    }
    const double s = sigma[p];
    const double r2 = dx * dx + dy * dy;
    if (r2 >= s * s) continue;
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r;
    const double ny = dy * inv_r;
    const double spring = HarmonicDampedContact::spring_force(r, s, stiffness[p]);
    const double damping = law.damping_force((vx[i] - vx[j]) * nx + (vy[i] - vy[j]) * ny);
    const double magnitude = spring + damping;
    const double fpx = magnitude * nx;
    const double fpy = magnitude * ny;
    fx[i] += fpx;
    fy[i] += fpy;
    fx[j] -= fpx;
    fy[j] -= fpy;
    if constexpr (kObserve) {
      // Eq. (4): r_ij,x F_ij,y, split into the spring and damping parts of F_ij.
      observed.virial_xy_conservative += dx * spring * ny;
      observed.virial_xy_damping += dx * damping * ny;
      observed.potential_energy += HarmonicDampedContact::energy(r, s);
      observed.bulk_contacts += (system.role[i] == ParticleRole::Bulk) +
                                (system.role[j] == ParticleRole::Bulk);
    }
  }
}

}  // namespace

template <bool kObserve>
PairObservables ForceCompute::loop(ParticleSystem& system, const NeighborList& list) const {
  PairObservables observed;
  std::fill(system.fx.begin(), system.fx.end(), 0.0);
  std::fill(system.fy.begin(), system.fy.end(), 0.0);
  pair_loop<kObserve, false>(system, list, law_, 0, list.wrapped_begin, observed);
  pair_loop<kObserve, true>(system, list, law_, list.wrapped_begin, list.pair_count(), observed);
  return observed;
}

void ForceCompute::compute(ParticleSystem& system, const NeighborList& list) const {
  loop<false>(system, list);
}

PairObservables ForceCompute::compute_observed(ParticleSystem& system,
                                               const NeighborList& list) const {
  return loop<true>(system, list);
}

double ForceCompute::potential_energy(const ParticleSystem& system, const NeighborList& list) const {
  double energy = 0.0;
  for (std::size_t p = 0; p < list.pair_count(); ++p) {
    const int i = list.first[p];
    const int j = list.second[p];
    const double dx = system.x[i] - system.x[j] + list.shift_x[p];
    const double dy = system.y[i] - system.y[j] + list.shift_y[p];
    const double s = 0.5 * (system.diameter[i] + system.diameter[j]);
    const double r = std::sqrt(dx * dx + dy * dy);
    if (r < s) energy += HarmonicDampedContact::energy(r, s);
  }
  return energy;
}

}  // namespace shearflow
