#include "progress_reporter.hpp"

#include <cmath>

namespace shearflow::worker {

ProgressReporter::ProgressReporter(std::FILE* stream, double interval_seconds)
    : stream_(stream), interval_seconds_(interval_seconds), last_line_(Clock::now()) {}

void ProgressReporter::start(const std::string& job_id, std::uint64_t attempt, std::uint64_t step) {
  job_label_ = job_id.substr(0, 12) + " (attempt " + std::to_string(attempt) + ")";
  last_line_ = Clock::now();
  last_step_ = step;
  steps_per_second_ = 0.0;
}

void ProgressReporter::update(std::uint64_t step, std::uint64_t total_steps, double time,
                              double t_end, bool force, std::optional<double> rotations) {
  const auto now = Clock::now();
  const double elapsed = std::chrono::duration<double>(now - last_line_).count();
  if (!force && elapsed < interval_seconds_) return;
  if (elapsed > 0.0 && step >= last_step_) {
    steps_per_second_ = static_cast<double>(step - last_step_) / elapsed;
  }
  const double percent = t_end > 0.0 ? 100.0 * time / t_end : 0.0;
  std::string eta = "?";
  if (steps_per_second_ > 0.0 && total_steps >= step) {
    eta = format_duration(static_cast<double>(total_steps - step) / steps_per_second_);
  }
  char turned[48] = "";
  if (rotations) std::snprintf(turned, sizeof turned, ", %.2f rotations", *rotations);
  std::fprintf(stream_,
               "[shearflow-worker] job %s: t = %.1f / %.1f (%.0f%%)%s, %.0f steps/s, ETA %s\n",
               job_label_.c_str(), time, t_end, percent, turned, steps_per_second_, eta.c_str());
  std::fflush(stream_);
  last_line_ = now;
  last_step_ = step;
}

void ProgressReporter::note(const std::string& message) {
  std::fprintf(stream_, "[shearflow-worker] %s\n", message.c_str());
  std::fflush(stream_);
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto total = static_cast<long long>(std::llround(seconds));
  char buffer[48];
  if (total >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%lldh%02lldm", total / 3600, (total % 3600) / 60);
  } else if (total >= 60) {
    std::snprintf(buffer, sizeof buffer, "%lldm%02llds", total / 60, total % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%llds", total);
  }
  return buffer;
}

}  // namespace shearflow::worker
