#include "backoff.hpp"

#include <algorithm>
#include <random>

namespace shearflow::worker {

Backoff::Backoff(double initial_seconds, double maximum_seconds)
    : initial_seconds_(initial_seconds), maximum_seconds_(maximum_seconds) {}

double Backoff::seconds_until_ready(Clock::time_point now) const {
  return std::max(0.0, std::chrono::duration<double>(next_try_ - now).count());
}

void Backoff::failure(Clock::time_point now) {
  delay_ = failures_ == 0 ? initial_seconds_ : std::min(maximum_seconds_, 2.0 * delay_);
  ++failures_;
  // +-20 % jitter so that many workers do not retry in lock step after a restart.
  thread_local std::minstd_rand jitter_source(std::random_device{}());
  std::uniform_real_distribution<double> jitter(0.8, 1.2);
  next_try_ = now + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>(delay_ * jitter(jitter_source)));
}

void Backoff::success() {
  failures_ = 0;
  delay_ = 0.0;
  next_try_ = Clock::time_point{};
}

}  // namespace shearflow::worker
