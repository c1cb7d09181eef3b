#include "couette_forces.hpp"

#include <algorithm>
#include <cmath>

namespace shearflow {

template <bool Friction>
CouettePairSums CouetteForces::loop(ParticleSystem& system, const CouetteNeighborList& list) const {
  CouettePairSums sums;
  std::fill(system.fx.begin(), system.fx.end(), 0.0);
  std::fill(system.fy.begin(), system.fy.end(), 0.0);
  if constexpr (Friction) std::fill(system.torque.begin(), system.torque.end(), 0.0);
  double* __restrict fx = system.fx.data();
  double* __restrict fy = system.fy.data();
  const double* __restrict x = system.x.data();
  const double* __restrict y = system.y.data();
  const double* __restrict vx = system.vx.data();
  const double* __restrict vy = system.vy.data();
  for (std::size_t p = 0; p < list.pair_count(); ++p) {
    const int i = list.first[p];
    const int j = list.second[p];
    const double dx = x[i] - x[j];
    const double dy = y[i] - y[j];
    const double s = list.sigma[p];
    const double r2 = dx * dx + dy * dy;
    if (r2 >= s * s) continue;
    const double r = std::sqrt(r2);
    const double nx = dx / r;
    const double ny = dy / r;
    // Eqs. (1)-(2): the spring and the normal damping along n.
    const double spring = HarmonicDampedContact::spring_force(r, s, list.stiffness[p]);
    const double damping = law_.damping_force((vx[i] - vx[j]) * nx + (vy[i] - vy[j]) * ny);
    const double magnitude = spring + damping;
    fx[i] += magnitude * nx;
    fy[i] += magnitude * ny;
    fx[j] -= magnitude * nx;
    fy[j] -= magnitude * ny;
    if constexpr (Friction) {
      const ContactGeometry contact{dx, dy, r, nx, ny, s};
      const TangentialDampedContact::PairTangential t =
          tangential_.pair(contact, vx[i] - vx[j], vy[i] - vy[j], 0.5 * system.diameter[i],
                           system.omega[i], 0.5 * system.diameter[j], system.omega[j]);
      fx[i] += t.fx;
      fy[i] += t.fy;
      fx[j] -= t.fx;
      fy[j] -= t.fy;
      system.torque[i] += t.torque_i;
      system.torque[j] += t.torque_j;
    }
    sums.potential_energy += HarmonicDampedContact::energy(r, s);
    sums.bulk_contacts +=
        (system.role[i] == ParticleRole::Bulk) + (system.role[j] == ParticleRole::Bulk);
  }
  return sums;
}

CouettePairSums CouetteForces::compute(ParticleSystem& system,
                                       const CouetteNeighborList& list) const {
  return tangential_.b_t > 0.0 ? loop<true>(system, list) : loop<false>(system, list);
}

double ring_torque(const ParticleSystem& system, ParticleRole role, bool friction) {
  double torque = 0.0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    if (system.role[i] != role) continue;
    torque += system.x[i] * system.fy[i] - system.y[i] * system.fx[i];
    if (friction) torque += system.torque[i];
  }
  return torque;
}

}  // namespace shearflow
