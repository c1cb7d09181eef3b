#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>

namespace shearflow {

// Throughput over a sliding wall-clock window, fed by the progress that workers
// report (heartbeats, sample uploads). Kept in memory: a live rate, not history.
class ProgressMeter {
 public:
  explicit ProgressMeter(double window_seconds = 60.0) : window_(window_seconds) {}

  // Records that `job_id` under `attempt` has reached `step` / simulated `time`.
  // Only forward progress within one attempt counts (a resume restarts the count).
  void record(const std::string& job_id, std::int64_t attempt, std::uint64_t step, double time,
              double now);

  struct Rate {
    double steps_per_second = 0.0;
    double simulated_time_per_second = 0.0;
  };
  Rate total(double now);
  // Steps per second of each job in the window.
  std::map<std::string, double> per_job(double now);
  double window_seconds() const { return window_; }

 private:
  struct Delta {
    double at;
    std::string job_id;
    double steps;
    double time;
  };
  struct Last {
    std::int64_t attempt;
    std::uint64_t step;
    double time;
  };
  void prune(double now);
  double span(double now) const;

  double window_;
  std::mutex mutex_;
  std::deque<Delta> deltas_;
  std::map<std::string, Last> last_;
  double first_record_ = -1.0;
};

}  // namespace shearflow
