#include "particle_system.hpp"

#include <algorithm>

namespace shearflow {

void ParticleSystem::resize(std::size_t n) {
  for (auto* array : {&x, &y, &vx, &vy, &fx, &fy, &omega, &torque, &diameter})
    array->assign(n, 0.0);
  role.assign(n, ParticleRole::Bulk);
}

std::size_t ParticleSystem::count(ParticleRole r) const {
  return static_cast<std::size_t>(std::count(role.begin(), role.end(), r));
}

}  // namespace shearflow
