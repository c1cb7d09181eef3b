#pragma once

#include <cstddef>
#include <vector>

#include "particle_system.hpp"
#include "spec.hpp"

namespace shearflow {

// The walls' own state that is not in the particle arrays (part of a checkpoint).
struct WallState {
  double top_displacement = 0.0;  // x travelled by the top wall since t = 0
  double top_velocity = 0.0;      // x velocity of the top wall
  std::vector<double> rest_y;     // y_i0 of each wall particle (bottom, then top), Eq. (3)
};

// Moves the rigid walls: the top wall at fixed velocity u, or (stress mode) as a
// rigid body in x under the applied force F = stress * L_x plus the bulk's force;
// either wall optionally vibrated as y = y0 + A sin(omega t) (Eq. 3). Particles are
// ordered bulk, bottom wall, top wall (see prepare_packing).
class WallDrive {
 public:
  WallDrive(const ExperimentSpec& spec, const ParticleSystem& system);

  // Wall velocities and rest heights at t = 0 (before the first step).
  WallState initial_state(ParticleSystem& system) const;
  // First half of a step: advances the wall particles to time t_new.
  void move(ParticleSystem& system, WallState& state, double t_new) const;
  // Second half of a step, after the forces at t_new: the rigid body's half kick.
  void finish_step(ParticleSystem& system, WallState& state) const;
  // x force from the bulk on the top (bottom) wall: sum of fx over its particles.
  double top_force(const ParticleSystem& system) const;
  double bottom_force(const ParticleSystem& system) const;

  std::size_t bulk_count() const { return bottom_begin_; }

 private:
  void vibrate(ParticleSystem& system, const WallState& state, std::size_t begin, std::size_t end,
               double t) const;
  void set_top_velocity(ParticleSystem& system, double velocity) const;

  ExperimentSpec spec_;
  std::size_t bottom_begin_, top_begin_, end_;
  double top_mass_;
  double applied_force_;
};

}  // namespace shearflow
