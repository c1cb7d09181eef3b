#pragma once

#include <cstddef>
#include <vector>

#include "particle_system.hpp"
#include "spec.hpp"

namespace shearflow {

// The rigid motion of one ring about the centre: a rotation at angular_velocity
// (counter-clockwise positive). The paper's proposed follow-up, a vibrated outer ring,
// is one more term in place() and velocity() (and a spec key), nothing else.
struct RingMotion {
  double angular_velocity = 0.0;

  // Where a ring particle at rest position (x0, y0) is at time t, and its velocity.
  void place(double x0, double y0, double t, double& x, double& y) const;
  void velocity(double x, double y, double& vx, double& vy) const;
};

// The rings' state that is not in the particle arrays (part of a checkpoint): each ring
// particle's position at t = 0, in particle order (inner ring, then outer ring).
struct RingState {
  std::vector<double> rest_x, rest_y;
};

// Moves the Couette cell's rings: the inner ring rotates rigidly at Omega, the outer ring
// stays still; the rings' particles carry their velocities into the damping. With
// dynamic friction (b_t > 0) they also spin with their ring, as parts of a rigid body:
// omega = Omega on the inner ring, 0 on the outer one (at b_t = 0 omega is untouched).
// Particles are ordered bulk, inner ring, outer ring (prepare_couette_packing).
class RingDrive {
 public:
  RingDrive(const ExperimentSpec& spec, const ParticleSystem& system);

  RingState initial_state(ParticleSystem& system) const;
  // Places the ring particles at time t with their velocities (and spins, b_t > 0).
  void move(ParticleSystem& system, const RingState& state, double t) const;

  std::size_t bulk_count() const { return inner_begin_; }

 private:
  RingMotion inner_, outer_;
  bool spinning_;  // b_t > 0
  std::size_t inner_begin_, outer_begin_, end_;
};

}  // namespace shearflow
