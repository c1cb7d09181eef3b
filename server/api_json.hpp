#pragma once

#include <nlohmann/json.hpp>
#include <optional>

#include "job_records.hpp"

namespace shearflow {

// JSON shapes of the HTTP API (docs/API.md).
nlohmann::json job_summary_json(const JobRecord& job);  // for lists
nlohmann::json job_json(const JobRecord& job);          // GET /api/v1/jobs/{id}
nlohmann::json sweep_json(const SweepRecord& sweep, std::optional<double> steps_per_second);
// A samples_stored event lists its indices instead of the samples themselves.
nlohmann::json event_json(const Event& event);

// Progress of a job as the fraction of simulated time done, in [0, 1].
double progress_fraction(const JobRecord& job);

}  // namespace shearflow
