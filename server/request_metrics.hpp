#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

#include "group_commit.hpp"

namespace shearflow {

// The route of a request as a bounded label, "METHOD /api/v1/jobs/{id}/samples": ids
// become {id}, so that the label set stays the size of docs/API.md's route list.
// Requests for no route are "unmatched", the static web files "static".
std::string route_label(std::string_view method, std::string_view path, int status);

// Per-route request durations (from routing to the response), as Prometheus histograms.
// Thread-safe.
class RequestMetrics {
 public:
  // Upper bounds of the duration buckets, seconds (the last one, +Inf, is implicit).
  static constexpr std::array<double, 12> kBounds = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                     0.1,   0.2,    0.5,   1.0,  2.5,   10.0};

  void record(const std::string& route, double seconds);
  // The histograms in the text exposition format (version 0.0.4):
  // shearflow_http_request_duration_seconds{route="..."}.
  std::string prometheus_text();

 private:
  struct Histogram {
    std::array<std::uint64_t, kBounds.size()> at_most{};
    std::uint64_t count = 0;
    double sum = 0.0;
  };
  std::mutex mutex_;
  std::map<std::string, Histogram> routes_;
};

// The group commits' batch sizes as a Prometheus histogram (shearflow_group_commit_batch_size).
std::string group_commit_prometheus_text(const GroupCommitStats& stats);

}  // namespace shearflow
