#pragma once

#include <cstdint>

#include "contact_law.hpp"
#include "couette_neighbor_list.hpp"
#include "particle_system.hpp"

namespace shearflow {

// Pair sums the Couette observables need, from the loop that computes the forces.
struct CouettePairSums {
  double potential_energy = 0.0;    // sum of V over overlapping pairs
  std::uint64_t bulk_contacts = 0;  // overlapping pairs counted once per bulk member
};

// The paper's contact law (contact_law.hpp) over a Couette neighbour list, each pair
// once (Newton's third law); overwrites fx, fy of every particle. The rings' particles
// carry their rigid velocities into the damping.
class CouetteForces {
 public:
  explicit CouetteForces(double b_n) : law_{b_n} {}

  CouettePairSums compute(ParticleSystem& system, const CouetteNeighborList& list) const;

 private:
  HarmonicDampedContact law_;
};

// z torque sum_i (x_i f_y,i - y_i f_x,i) about the centre on the particles of `role`
// (after compute: a ring's forces all come from the bulk, ring-ring pairs being unlisted).
double ring_torque(const ParticleSystem& system, ParticleRole role);

}  // namespace shearflow
