#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace shearflow {

class Store;
class ProgressMeter;

// GET /api/v1/status: jobs by state, per-job progress, throughput, ETA per sweep.
nlohmann::json status_report(Store& store, ProgressMeter& meter);

// GET /metrics in the Prometheus text exposition format (version 0.0.4).
std::string prometheus_metrics(Store& store, ProgressMeter& meter,
                               const std::map<int, std::int64_t>& http_responses);

}  // namespace shearflow
