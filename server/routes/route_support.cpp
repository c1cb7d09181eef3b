#include "routes/route_support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "aggregate_projection.hpp"
#include "sample.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {

using nlohmann::json;
namespace an = analysis;

json number(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}
json number(const std::optional<double>& value) {
  return value ? number(*value) : json(nullptr);
}
json numbers(const std::vector<double>& values) {
  json served = json::array();
  for (double v : values) served.push_back(number(v));
  return served;
}

const std::set<std::string> kAnalysisOptions = {
    "format",        "threshold", "smoothing", "reference_fraction",
    "excluded_bins", "reference", "until"};

std::set<std::string> with(std::set<std::string> options, std::initializer_list<const char*> more) {
  for (const char* key : more) options.insert(key);
  return options;
}

double option_number(const PointQuery& query, const std::string& key, double fallback) {
  const auto it = query.options.find(key);
  return it == query.options.end() ? fallback : parse_query_number(key, it->second);
}

std::string option_word(const PointQuery& query, const std::string& key,
                        const std::string& fallback, const std::set<std::string>& allowed) {
  const auto it = query.options.find(key);
  if (it == query.options.end()) return fallback;
  if (!allowed.contains(it->second)) {
    std::string list;
    for (const auto& word : allowed) list += (list.empty() ? "" : "|") + word;
    throw std::invalid_argument("query '" + key + "' = \"" + it->second.substr(0, 60) +
                                "\" must be one of " + list);
  }
  return it->second;
}

bool wants_csv(const PointQuery& query) {
  return option_word(query, "format", "json", {"json", "csv"}) == "csv";
}

void require_key(const PointQuery& query, const std::string& key) {
  if (!query.has(key)) throw std::invalid_argument("query '" + key + "' is required");
}

// The default relative width of the log-time window the profiles are averaged over
// before t_l is read (t +- 15 %, 0.13 decades): wide enough that, with a dozen seeds, the
// noise floor of <Delta>_y lies well below the threshold for u >= 0.07; t_l at the
// largest u moves by under 2 % against a window of +- 5 %.
constexpr double kDefaultSmoothing = 0.3;

an::LinearizationOptions linearization_options(const PointQuery& query) {
  an::LinearizationOptions options;
  options.threshold = option_number(query, "threshold", 0.05);
  options.nonlinearity.smoothing = option_number(query, "smoothing", kDefaultSmoothing);
  if (!(options.nonlinearity.smoothing >= 0.0 && options.nonlinearity.smoothing < 2.0)) {
    throw std::invalid_argument(
        "query 'smoothing' = " + std::to_string(options.nonlinearity.smoothing) +
        " must lie in [0, 2)");
  }
  if (!(options.threshold > 0.0)) {
    throw std::invalid_argument("query 'threshold' = " + std::to_string(options.threshold) +
                                " must be positive");
  }
  options.nonlinearity.reference_fraction = option_number(query, "reference_fraction", 0.25);
  const double fraction = options.nonlinearity.reference_fraction;
  if (!(fraction > 0.0 && fraction <= 1.0)) {
    throw std::invalid_argument("query 'reference_fraction' = " + std::to_string(fraction) +
                                " must lie in (0, 1]");
  }
  const double excluded = option_number(query, "excluded_bins", 1.0);
  if (!(excluded >= 0.0 && excluded <= 1000.0) || excluded != std::floor(excluded)) {
    throw std::invalid_argument("query 'excluded_bins' = " + std::to_string(excluded) +
                                " must be a non-negative integer");
  }
  options.nonlinearity.excluded_bins = static_cast<std::size_t>(excluded);
  options.linear_reference =
      option_word(query, "reference", "late", {"late", "linear"}) == "linear";
  return options;
}

std::set<std::string> varied_keys(const PointQuery& query, const std::string& key) {
  if (key == "omega" && !query.has("vibrated_wall")) return {"omega", "vibrated_wall"};
  return {key};
}

void no_match(const json& wanted, const std::set<std::string>& varied) {
  json asked = wanted;
  std::string any;
  for (const auto& key : varied) {
    asked.erase(key);
    any += (any.empty() ? "" : ", ") + key;
  }
  throw NotFoundError("no parameter point matches " + asked.dump() +
                      (any.empty() ? "" : " (any " + any + ")") +
                      "; GET /api/v1/points lists the points");
}

std::vector<PointSummary> select_points(const std::vector<PointSummary>& all, const json& wanted,
                                        const std::set<std::string>& varied,
                                        const std::string& order_key) {
  std::vector<PointSummary> chosen;
  for (const auto& point : all) {
    if (point_matches(point.spec, wanted, varied)) chosen.push_back(point);
  }
  if (!order_key.empty()) {
    std::stable_sort(chosen.begin(), chosen.end(), [&](const auto& a, const auto& b) {
      const json& x = a.spec.at(order_key);
      const json& y = b.spec.at(order_key);
      if (x.is_number() && y.is_number()) return x.get<double>() < y.get<double>();
      return x.dump() < y.dump();
    });
  }
  return chosen;
}

std::vector<PointSummary> all_points(Store& store) {
  return store.read([](SqliteDatabase& db) { return read_points(db, std::nullopt); });
}

PointSummary single_point(const std::vector<PointSummary>& all, const json& wanted) {
  const std::vector<PointSummary> chosen = select_points(all, wanted, {});
  if (chosen.empty()) no_match(wanted, {});
  return *std::max_element(chosen.begin(), chosen.end(), [](const auto& a, const auto& b) {
    return a.with_samples < b.with_samples;
  });
}

double until_option(const PointQuery& query) {
  const double until = option_number(query, "until", std::numeric_limits<double>::infinity());
  if (!(until > 0.0)) {
    throw std::invalid_argument("query 'until' = " + query.options.at("until").substr(0, 60) +
                                " must be a positive time");
  }
  return until;
}

namespace {
template <typename Rows>
Rows at_midpoints(Rows rows, const PointSummary& point) {
  const double interval = point.spec.at("sample_interval").get<double>();
  for (auto& row : rows) row.time = averaging_midpoint(row.time, interval);
  return rows;
}
}  // namespace

std::vector<an::GroupedProfileSeries> grouped_v_x(Store& store,
                                                  const std::vector<PointSummary>& points,
                                                  double until) {
  auto rows = store.read([&](SqliteDatabase& db) {
    std::vector<std::vector<VxGroupSums>> all_rows;
    for (const auto& point : points) all_rows.push_back(read_vx_groups(db, point.key));
    return all_rows;
  });
  // A sample ends at a multiple of sample_interval; the tolerance keeps one that ends at
  // `until` whatever the rounding of its stored time.
  const double last = until * (1.0 + 1e-12);
  for (auto& point_rows : rows) {
    std::erase_if(point_rows, [last](const VxGroupSums& row) { return row.time > last; });
  }
  // Moved, not copied: a copy of every point's sums at once doubled the peak heap, and
  // its page faults made tables/tl twice as slow as one point at a time.
  std::vector<an::GroupedProfileSeries> series;
  series.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    series.emplace_back(at_midpoints(std::move(rows[i]), points[i]));
  }
  return series;
}

an::GroupedProfileSeries grouped_v_x(Store& store, const PointSummary& point, double until) {
  return std::move(grouped_v_x(store, std::vector<PointSummary>{point}, until).front());
}

std::vector<EnsembleSums> ensemble_at_midpoints(Store& store, const PointSummary& point) {
  return at_midpoints(store.read([&](SqliteDatabase& db) { return read_ensemble(db, point.key); }),
                      point);
}

void Summary::add(std::int64_t seeds, bool in_progress) {
  seeds_.push_back(seeds);
  in_progress_ = in_progress_ || in_progress;
}

void Summary::put(json& body) const {
  body["seeds"] = seeds_.empty() ? 0 : *std::min_element(seeds_.begin(), seeds_.end());
  body["in_progress"] = in_progress_;
}

namespace {

// Each job's time average of a profile over its steady samples (for dvy2_phase, over its
// samples that have it; jobs without are left out), of the first job's bin count.
std::vector<std::vector<double>> job_averages(const std::vector<SteadySums>& jobs,
                                              AggregateProfile which) {
  std::vector<std::vector<double>> averages;
  std::size_t bins = 0;
  for (const auto& job : jobs) {
    if (job.samples == 0) continue;
    const AggregateLayout layout{job.bins};
    const double samples = layout.samples_of(which, job.sums, static_cast<double>(job.samples));
    if (!(samples > 0.0)) continue;
    if (averages.empty()) bins = job.bins;
    if (job.bins != bins) continue;
    const auto first = job.sums.begin() + static_cast<std::ptrdiff_t>(layout.profile(which));
    std::vector<double> average(first, first + static_cast<std::ptrdiff_t>(job.bins));
    for (double& v : average) v /= samples;
    averages.push_back(std::move(average));
  }
  return averages;
}

}  // namespace

SteadyEstimate steady_of(Store& store, const PointSummary& point) {
  const auto jobs = store.read([&](SqliteDatabase& db) { return read_steady(db, point.key); });
  std::vector<double> stress, wall_stress;
  for (const auto& job : jobs) {
    if (job.samples == 0) continue;
    const AggregateLayout layout{job.bins};
    const double samples = static_cast<double>(job.samples);
    stress.push_back(job.sums[layout.scalar(AggregateScalar::ShearStress)] / samples);
    // The wall stress a yield run applies, F / L_x: each wall's time average, in magnitude.
    wall_stress.push_back(0.5 *
                          (std::abs(job.sums[layout.scalar(AggregateScalar::WallStressTop)]) +
                           std::abs(job.sums[layout.scalar(AggregateScalar::WallStressBottom)])) /
                          samples);
  }
  SteadyEstimate estimate;
  estimate.stress = an::mean_with_error(stress);
  estimate.wall_stress = an::mean_with_error(wall_stress);
  estimate.seeds = estimate.stress.count;
  if (estimate.seeds == 0) {
    estimate.stress.mean = estimate.wall_stress.mean = std::numeric_limits<double>::quiet_NaN();
  }
  estimate.v_x = an::profile_mean_with_error(job_averages(jobs, AggregateProfile::VelocityX));
  estimate.phi = an::profile_mean_with_error(job_averages(jobs, AggregateProfile::PackingFraction));
  estimate.dvy2 =
      an::profile_mean_with_error(job_averages(jobs, AggregateProfile::VelocityFluctuation));
  estimate.dvy2_phase =
      an::profile_mean_with_error(job_averages(jobs, AggregateProfile::VelocityFluctuationPhase));
  return estimate;
}

}  // namespace shearflow
