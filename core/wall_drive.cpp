#include "wall_drive.hpp"

#include <cmath>

namespace shearflow {

WallDrive::WallDrive(const ExperimentSpec& spec, const ParticleSystem& system)
    : spec_(spec),
      bottom_begin_(system.count(ParticleRole::Bulk)),
      top_begin_(bottom_begin_ + system.count(ParticleRole::BottomWall)),
      end_(system.size()),
      top_mass_(static_cast<double>(end_ - top_begin_)),
      applied_force_(spec.mode == DriveMode::Stress ? spec.stress * spec.L_x() : 0.0) {}

WallState WallDrive::initial_state(ParticleSystem& system) const {
  WallState state;
  state.rest_y.assign(system.y.begin() + static_cast<std::ptrdiff_t>(bottom_begin_),
                      system.y.end());
  state.top_velocity = spec_.mode == DriveMode::Velocity ? spec_.u : 0.0;
  set_top_velocity(system, state.top_velocity);
  for (std::size_t i = bottom_begin_; i < top_begin_; ++i) system.vx[i] = 0.0;
  for (std::size_t i = bottom_begin_; i < end_; ++i) system.vy[i] = 0.0;
  if (spec_.vibrated_wall == VibratedWall::Bottom)
    vibrate(system, state, bottom_begin_, top_begin_, 0.0);
  if (spec_.vibrated_wall == VibratedWall::Top) vibrate(system, state, top_begin_, end_, 0.0);
  return state;
}

void WallDrive::move(ParticleSystem& system, WallState& state, double t_new) const {
  const double dt = spec_.dt;
  if (spec_.mode == DriveMode::Stress) {
    state.top_velocity += 0.5 * dt * (applied_force_ + top_force(system)) / top_mass_;
    set_top_velocity(system, state.top_velocity);
  }
  const double step_x = state.top_velocity * dt;
  for (std::size_t i = top_begin_; i < end_; ++i) system.x[i] += step_x;
  state.top_displacement += step_x;
  if (spec_.vibrated_wall == VibratedWall::Bottom)
    vibrate(system, state, bottom_begin_, top_begin_, t_new);
  if (spec_.vibrated_wall == VibratedWall::Top) vibrate(system, state, top_begin_, end_, t_new);
}

void WallDrive::finish_step(ParticleSystem& system, WallState& state) const {
  if (spec_.mode != DriveMode::Stress) return;
  state.top_velocity += 0.5 * spec_.dt * (applied_force_ + top_force(system)) / top_mass_;
  set_top_velocity(system, state.top_velocity);
}

double WallDrive::top_force(const ParticleSystem& system) const {
  double force = 0.0;
  for (std::size_t i = top_begin_; i < end_; ++i) force += system.fx[i];
  return force;
}

double WallDrive::bottom_force(const ParticleSystem& system) const {
  double force = 0.0;
  for (std::size_t i = bottom_begin_; i < top_begin_; ++i) force += system.fx[i];
  return force;
}

// Eq. (3): y_i = y_i0 + A sin(omega t), with the matching velocity.
void WallDrive::vibrate(ParticleSystem& system, const WallState& state, std::size_t begin,
                        std::size_t end, double t) const {
  const double offset = spec_.amplitude * std::sin(spec_.omega * t);
  const double velocity = spec_.amplitude * spec_.omega * std::cos(spec_.omega * t);
  for (std::size_t i = begin; i < end; ++i) {
    system.y[i] = state.rest_y[i - bottom_begin_] + offset;
    system.vy[i] = velocity;
  }
}

void WallDrive::set_top_velocity(ParticleSystem& system, double velocity) const {
  for (std::size_t i = top_begin_; i < end_; ++i) system.vx[i] = velocity;
}

}  // namespace shearflow
