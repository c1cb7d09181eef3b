#include "status_report.hpp"

#include <sstream>

#include "api_json.hpp"
#include "progress_meter.hpp"
#include "store.hpp"

namespace shearflow {

using nlohmann::json;

namespace {

// Steps per second of each sweep: the sum over its jobs' recent rates.
std::map<std::string, double> sweep_rates(Store& store,
                                          const std::map<std::string, double>& per_job,
                                          const std::vector<SweepRecord>& sweeps) {
  std::map<std::string, double> rates;
  for (const SweepRecord& sweep : sweeps) {
    double rate = 0.0;
    if (!per_job.empty()) {
      JobFilter filter;
      filter.sweep_id = sweep.id;
      filter.limit = 100000;
      for (const JobRecord& job : store.jobs(filter)) {
        auto found = per_job.find(job.id);
        if (found != per_job.end()) rate += found->second;
      }
    }
    rates[sweep.id] = rate;
  }
  return rates;
}

}  // namespace

json status_report(Store& store, ProgressMeter& meter) {
  const double now = store.now();
  const auto by_state = store.jobs_by_state();
  std::int64_t total = 0;
  for (const auto& [state, count] : by_state) total += count;
  const ProgressMeter::Rate rate = meter.total(now);
  const auto per_job = meter.per_job(now);
  const auto sweeps = store.sweeps();
  const auto rates = sweep_rates(store, per_job, sweeps);

  json sweep_list = json::array();
  for (const SweepRecord& sweep : sweeps) {
    json entry = sweep_json(sweep, rates.at(sweep.id));
    entry.erase("request");
    sweep_list.push_back(std::move(entry));
  }
  JobFilter all;
  all.limit = 100000;
  json job_list = json::array();
  for (const JobRecord& job : store.jobs(all)) {
    auto found = per_job.find(job.id);
    job_list.push_back(
        json{{"id", job.id},
             {"state", to_string(job.state)},
             {"time", job.state == JobState::Completed ? job.t_end : job.progress_time},
             {"t_end", job.t_end},
             {"progress", progress_fraction(job)},
             {"attempt", job.attempt},
             {"worker", job.worker ? json(*job.worker) : json(nullptr)},
             {"steps_per_second", found == per_job.end() ? 0.0 : found->second}});
  }
  return json{{"time", now},
              {"jobs_total", total},
              {"jobs_by_state", by_state},
              {"throughput",
               {{"steps_per_second", rate.steps_per_second},
                {"simulated_time_per_second", rate.simulated_time_per_second},
                {"window_seconds", meter.window_seconds()}}},
              {"sweeps", sweep_list},
              {"jobs", job_list}};
}

std::string prometheus_metrics(Store& store, ProgressMeter& meter,
                               const std::map<int, std::int64_t>& http_responses) {
  const double now = store.now();
  const StoreCounters counters = store.counters();
  const ProgressMeter::Rate rate = meter.total(now);
  std::ostringstream out;
  out.precision(17);
  out << "# HELP shearflow_jobs Jobs by state.\n# TYPE shearflow_jobs gauge\n";
  for (const auto& [state, count] : store.jobs_by_state()) {
    out << "shearflow_jobs{state=\"" << state << "\"} " << count << "\n";
  }
  auto metric = [&](const char* name, const char* type, const char* help, auto value) {
    out << "# HELP " << name << " " << help << "\n# TYPE " << name << " " << type << "\n"
        << name << " " << value << "\n";
  };
  metric("shearflow_sweeps", "gauge", "Sweeps submitted.", counters.sweeps);
  metric("shearflow_events_total", "counter", "Events appended to the log.", counters.events);
  metric("shearflow_samples_stored", "gauge", "Samples stored over all jobs.", counters.samples);
  metric("shearflow_leases_granted_total", "counter", "Leases granted.", counters.leases_granted);
  metric("shearflow_leases_expired_total", "counter", "Leases that expired.",
         counters.leases_expired);
  metric("shearflow_checkpoint_bytes", "gauge", "Bytes in the latest checkpoints.",
         counters.checkpoint_bytes);
  metric("shearflow_throughput_steps_per_second", "gauge",
         "Time steps per wall-clock second over all workers, sliding window.",
         rate.steps_per_second);
  metric("shearflow_throughput_simulated_time_per_second", "gauge",
         "Simulated time per wall-clock second over all workers, sliding window.",
         rate.simulated_time_per_second);
  out << "# HELP shearflow_http_responses_total HTTP responses by status code.\n"
      << "# TYPE shearflow_http_responses_total counter\n";
  for (const auto& [status, count] : http_responses) {
    out << "shearflow_http_responses_total{code=\"" << status << "\"} " << count << "\n";
  }
  return out.str();
}

}  // namespace shearflow
