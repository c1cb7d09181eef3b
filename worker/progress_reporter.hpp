#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

namespace shearflow::worker {

// Prints one progress line per interval to a stream (stderr): job, simulated time
// against t_end, steps per second since the last line, and the time left.
class ProgressReporter {
 public:
  explicit ProgressReporter(std::FILE* stream, double interval_seconds = 5.0);

  // Starts a job: the line prefix and the point from which the rate is measured.
  void start(const std::string& job_id, std::uint64_t attempt, std::uint64_t step);
  // Prints a line when the interval has passed, or at once when `force`; a Couette
  // job's line also shows the inner ring's `rotations`.
  void update(std::uint64_t step, std::uint64_t total_steps, double time, double t_end,
              bool force = false, std::optional<double> rotations = std::nullopt);
  // A free-form line with the worker's prefix.
  void note(const std::string& message);

 private:
  using Clock = std::chrono::steady_clock;
  std::FILE* stream_;
  double interval_seconds_;
  std::string job_label_;
  Clock::time_point last_line_;
  std::uint64_t last_step_ = 0;
  double steps_per_second_ = 0.0;
};

// "1h02m", "3m05s", "42s": a duration for people.
std::string format_duration(double seconds);

}  // namespace shearflow::worker
