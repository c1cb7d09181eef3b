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
// carry their rigid velocities into the damping. With b_t > 0 (dynamic friction) each
// pair also gets the planar cell's tangential damping (TangentialDampedContact::pair,
// the rings' particles spinning with their ring) and torque is overwritten; at b_t = 0
// the loop is the normal law alone and torque is left untouched.
class CouetteForces {
 public:
  explicit CouetteForces(double b_n, double b_t = 0.0) : law_{b_n}, tangential_{b_t} {}

  CouettePairSums compute(ParticleSystem& system, const CouetteNeighborList& list) const;

 private:
  template <bool Friction>
  CouettePairSums loop(ParticleSystem& system, const CouetteNeighborList& list) const;

  HarmonicDampedContact law_;
  TangentialDampedContact tangential_;
};

// z torque about the centre on the particles of `role`: sum_i (x_i f_y,i - y_i f_x,i),
// plus, with dynamic friction (`friction`), the contact torques on them (a ring particle
// is fixed to its ring). After compute: a ring's forces all come from the bulk, ring-ring
// pairs being unlisted.
double ring_torque(const ParticleSystem& system, ParticleRole role, bool friction = false);

}  // namespace shearflow
