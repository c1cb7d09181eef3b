#include "force_compute.hpp"

#include <algorithm>
#include <cmath>

namespace shearflow {

template <bool kObserve>
PairObservables ForceCompute::loop(ParticleSystem& system, const NeighborList& list) const {
  PairObservables observed;
  const std::size_t n = system.size();
  double* __restrict fx = system.fx.data();
  double* __restrict fy = system.fy.data();
  std::fill(fx, fx + n, 0.0);
  std::fill(fy, fy + n, 0.0);
  const double* __restrict x = system.x.data();
  const double* __restrict y = system.y.data();
  const double* __restrict vx = system.vx.data();
  const double* __restrict vy = system.vy.data();
  const double* __restrict diameter = system.diameter.data();
  const std::int32_t* __restrict first = list.first.data();
  const std::int32_t* __restrict second = list.second.data();
  const double* __restrict shift_x = list.shift_x.data();
  const double* __restrict shift_y = list.shift_y.data();
  const std::size_t pairs = list.pair_count();

  for (std::size_t p = 0; p < pairs; ++p) {
    const int i = first[p];
    const int j = second[p];
    const double dx = x[i] - x[j] + shift_x[p];
    const double dy = y[i] - y[j] + shift_y[p];
    const double s = 0.5 * (diameter[i] + diameter[j]);
    const double r2 = dx * dx + dy * dy;
    if (r2 >= s * s) continue;
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r;
    const double ny = dy * inv_r;
    const double spring = HarmonicDampedContact::spring_force(r, s);
    const double damping = law_.damping_force((vx[i] - vx[j]) * nx + (vy[i] - vy[j]) * ny);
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
