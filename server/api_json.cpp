#include "api_json.hpp"

#include <algorithm>

namespace shearflow {

using nlohmann::json;

namespace {

json optional_json(const std::optional<std::string>& value) {
  return value ? json(*value) : json(nullptr);
}

json optional_json(const std::optional<double>& value) {
  return value ? json(*value) : json(nullptr);
}

}  // namespace

double progress_fraction(const JobRecord& job) {
  if (job.state == JobState::Completed) return 1.0;
  if (job.t_end <= 0.0) return 0.0;
  return std::clamp(job.progress_time / job.t_end, 0.0, 1.0);
}

json job_summary_json(const JobRecord& job) {
  return json{{"id", job.id},
              {"state", to_string(job.state)},
              {"seed", job.seed},
              {"attempt", job.attempt},
              {"failed_attempts", job.failed_attempts},
              {"worker", optional_json(job.worker)},
              {"lease_expires_at", optional_json(job.lease_expires_at)},
              {"progress",
               {{"step", job.progress_step},
                {"total_steps", job.total_steps},
                {"time", job.progress_time},
                {"t_end", job.t_end},
                {"fraction", progress_fraction(job)}}},
              {"samples_stored", job.samples_stored},
              {"samples_expected", job.samples_expected},
              {"last_error", optional_json(job.last_error)},
              {"created_at", job.created_at},
              {"updated_at", job.updated_at},
              {"finished_at", optional_json(job.finished_at)},
              {"spec", job.spec}};
}

json job_json(const JobRecord& job) {
  json out = job_summary_json(job);
  out["checkpoint"] =
      job.checkpoint ? protocol::checkpoint_to_json(job.id, *job.checkpoint) : json(nullptr);
  out["sweeps"] = job.sweep_ids;
  return out;
}

json sweep_json(const SweepRecord& sweep, std::optional<double> steps_per_second) {
  json eta = nullptr;
  if (sweep.remaining_steps == 0) {
    eta = 0.0;
  } else if (steps_per_second && *steps_per_second > 0.0) {
    eta = static_cast<double>(sweep.remaining_steps) / *steps_per_second;
  }
  return json{{"id", sweep.id},
              {"name", sweep.name},
              {"created_at", sweep.created_at},
              {"request", sweep.request},
              {"jobs_total", sweep.jobs_total},
              {"jobs_by_state", sweep.jobs_by_state},
              {"total_steps", sweep.total_steps},
              {"done_steps", sweep.done_steps},
              {"remaining_steps", sweep.remaining_steps},
              {"progress", sweep.total_steps ? static_cast<double>(sweep.done_steps) /
                                                   static_cast<double>(sweep.total_steps)
                                             : 0.0},
              {"steps_per_second", steps_per_second.value_or(0.0)},
              {"eta_seconds", eta}};
}

json event_json(const Event& event) {
  json payload = payload_to_json(event.payload);
  if (const auto* stored = std::get_if<SamplesStored>(&event.payload)) {
    payload = json{{"first_index", stored->first_index}, {"count", stored->count}};
  }
  return json{{"seq", event.seq},
              {"time", event.time},
              {"type", to_string(event.type())},
              {"sweep_id", optional_json(event.sweep_id)},
              {"job_id", optional_json(event.job_id)},
              {"attempt", event.attempt ? json(*event.attempt) : json(nullptr)},
              {"payload", payload}};
}

}  // namespace shearflow
