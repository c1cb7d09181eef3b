#include "progress_meter.hpp"

#include <algorithm>

namespace shearflow {

void ProgressMeter::record(const std::string& job_id, std::int64_t attempt, std::uint64_t step,
                           double time, double now) {
  std::lock_guard lock(mutex_);
  if (first_record_ < 0.0) first_record_ = now;
  auto found = last_.find(job_id);
  if (found != last_.end() && found->second.attempt == attempt && step > found->second.step) {
    deltas_.push_back({now, job_id, static_cast<double>(step - found->second.step),
                       std::max(0.0, time - found->second.time)});
  }
  last_[job_id] = {attempt, step, time};
  prune(now);
}

void ProgressMeter::prune(double now) {
  while (!deltas_.empty() && deltas_.front().at < now - window_) deltas_.pop_front();
}

double ProgressMeter::span(double now) const {
  if (first_record_ < 0.0) return window_;
  return std::clamp(now - first_record_, 1.0, window_);
}

ProgressMeter::Rate ProgressMeter::total(double now) {
  std::lock_guard lock(mutex_);
  prune(now);
  Rate rate;
  for (const Delta& delta : deltas_) {
    rate.steps_per_second += delta.steps;
    rate.simulated_time_per_second += delta.time;
  }
  rate.steps_per_second /= span(now);
  rate.simulated_time_per_second /= span(now);
  return rate;
}

std::map<std::string, double> ProgressMeter::per_job(double now) {
  std::lock_guard lock(mutex_);
  prune(now);
  std::map<std::string, double> rates;
  for (const Delta& delta : deltas_) rates[delta.job_id] += delta.steps;
  for (auto& [job, steps] : rates) steps /= span(now);
  return rates;
}

}  // namespace shearflow
