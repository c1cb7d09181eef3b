#include "request_metrics.hpp"

#include <sstream>
#include <vector>

namespace shearflow {
namespace {

std::vector<std::string_view> split_path(std::string_view path) {
  std::vector<std::string_view> parts;
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    parts.push_back(path.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

// A bucket bound as Prometheus writes it ("0.005", "10", "+Inf").
std::string bound_text(double bound) {
  std::ostringstream out;
  out << bound;
  return out.str();
}

}  // namespace

std::string route_label(std::string_view method, std::string_view path, int status) {
  if (status == 404 || status == 405) return "unmatched";
  if (path == "/healthz" || path == "/metrics")
    return std::string(method) + " " + std::string(path);
  if (path.rfind("/api/v1/", 0) != 0) return "static";
  const auto parts = split_path(path);  // "api", "v1", family, ...
  std::string label(method);
  label.append(" /api/v1");
  for (std::size_t i = 2; i < parts.size(); ++i) {
    // The segment after jobs/ or sweeps/ is an id, except the fixed /api/v1/jobs/retry.
    const bool id = i == 3 && (parts[2] == "jobs" || parts[2] == "sweeps") && parts[3] != "retry";
    label += '/';
    label.append(id ? std::string_view("{id}") : parts[i]);
  }
  return label;
}

void RequestMetrics::record(const std::string& route, double seconds) {
  std::lock_guard lock(mutex_);
  Histogram& histogram = routes_[route];
  for (std::size_t b = 0; b < kBounds.size(); ++b) {
    if (seconds <= kBounds[b]) ++histogram.at_most[b];
  }
  ++histogram.count;
  histogram.sum += seconds;
}

std::string RequestMetrics::prometheus_text() {
  std::map<std::string, Histogram> routes;
  {
    std::lock_guard lock(mutex_);
    routes = routes_;
  }
  std::ostringstream out;
  out.precision(17);
  const char* name = "shearflow_http_request_duration_seconds";
  out << "# HELP " << name << " Time from routing a request to its response, by route.\n"
      << "# TYPE " << name << " histogram\n";
  for (const auto& [route, histogram] : routes) {
    for (std::size_t b = 0; b < kBounds.size(); ++b) {
      out << name << "_bucket{route=\"" << route << "\",le=\"" << bound_text(kBounds[b]) << "\"} "
          << histogram.at_most[b] << "\n";
    }
    out << name << "_bucket{route=\"" << route << "\",le=\"+Inf\"} " << histogram.count << "\n"
        << name << "_sum{route=\"" << route << "\"} " << histogram.sum << "\n"
        << name << "_count{route=\"" << route << "\"} " << histogram.count << "\n";
  }
  return out.str();
}

std::string group_commit_prometheus_text(const GroupCommitStats& stats) {
  std::ostringstream out;
  const char* name = "shearflow_group_commit_batch_size";
  out << "# HELP " << name << " Write commands carried by each committed transaction.\n"
      << "# TYPE " << name << " histogram\n";
  for (std::size_t b = 0; b < GroupCommitStats::kBounds.size(); ++b) {
    out << name << "_bucket{le=\"" << bound_text(GroupCommitStats::kBounds[b]) << "\"} "
        << stats.at_most[b] << "\n";
  }
  out << name << "_bucket{le=\"+Inf\"} " << stats.batches << "\n"
      << name << "_sum " << stats.commands << "\n"
      << name << "_count " << stats.batches << "\n";
  return out.str();
}

}  // namespace shearflow
