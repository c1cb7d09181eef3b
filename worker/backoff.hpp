#pragma once

#include <chrono>

namespace shearflow::worker {

// Exponential backoff with jitter between retries to an unreachable server: the wait
// doubles after each failure up to a ceiling and resets after a success.
class Backoff {
 public:
  using Clock = std::chrono::steady_clock;

  explicit Backoff(double initial_seconds = 0.25, double maximum_seconds = 15.0);

  bool ready(Clock::time_point now = Clock::now()) const { return now >= next_try_; }
  double seconds_until_ready(Clock::time_point now = Clock::now()) const;
  void failure(Clock::time_point now = Clock::now());
  void success();
  bool failing() const { return failures_ > 0; }
  double current_delay() const { return delay_; }

 private:
  double initial_seconds_;
  double maximum_seconds_;
  double delay_ = 0.0;
  int failures_ = 0;
  Clock::time_point next_try_{};
};

}  // namespace shearflow::worker
