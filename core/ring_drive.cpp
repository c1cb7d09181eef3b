#include "ring_drive.hpp"

#include <cmath>
#include <stdexcept>

namespace shearflow {

void RingMotion::place(double x0, double y0, double t, double& x, double& y) const {
  const double angle = angular_velocity * t;
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  x = c * x0 - s * y0;
  y = s * x0 + c * y0;
}

void RingMotion::velocity(double x, double y, double& vx, double& vy) const {
  vx = -angular_velocity * y;  // Omega z x r
  vy = angular_velocity * x;
}

RingDrive::RingDrive(const ExperimentSpec& spec, const ParticleSystem& system)
    : inner_{spec.Omega}, outer_{0.0}, spinning_(spec.b_t > 0.0) {
  inner_begin_ = system.count(ParticleRole::Bulk);
  outer_begin_ = inner_begin_ + system.count(ParticleRole::InnerRing);
  end_ = system.size();
  for (std::size_t i = 0; i < end_; ++i) {
    const ParticleRole expected = i < inner_begin_   ? ParticleRole::Bulk
                                  : i < outer_begin_ ? ParticleRole::InnerRing
                                                     : ParticleRole::OuterRing;
    if (system.role[i] != expected) {
      throw std::invalid_argument("ring drive: particles not ordered bulk, inner, outer ring");
    }
  }
}

RingState RingDrive::initial_state(ParticleSystem& system) const {
  RingState state;
  for (std::size_t i = inner_begin_; i < end_; ++i) {
    state.rest_x.push_back(system.x[i]);
    state.rest_y.push_back(system.y[i]);
  }
  move(system, state, 0.0);
  return state;
}

void RingDrive::move(ParticleSystem& system, const RingState& state, double t) const {
  for (std::size_t i = inner_begin_; i < end_; ++i) {
    const RingMotion& motion = i < outer_begin_ ? inner_ : outer_;
    const std::size_t k = i - inner_begin_;
    motion.place(state.rest_x[k], state.rest_y[k], t, system.x[i], system.y[i]);
    motion.velocity(system.x[i], system.y[i], system.vx[i], system.vy[i]);
    if (spinning_) system.omega[i] = motion.angular_velocity;
  }
}

}  // namespace shearflow
