#include "aggregate_routes.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <utility>

#include "aggregate_projection.hpp"
#include "analysis/ensemble.hpp"
#include "analysis/nonlinearity.hpp"
#include "analysis/power_law_fit.hpp"
#include "analysis/shear_wave.hpp"
#include "analysis/statistics.hpp"
#include "analysis/temperature_difference.hpp"
#include "analysis/yield_stress.hpp"
#include "couette_routes.hpp"
#include "glass_route.hpp"
#include "json/spec_json.hpp"
#include "packing.hpp"
#include "route_answer.hpp"
#include "sample.hpp"
#include "spec.hpp"
#include "store.hpp"
#include "store_errors.hpp"

namespace shearflow {
namespace {

using nlohmann::json;
namespace an = analysis;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json number(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}
json number(const std::optional<double>& value) {
  return value ? number(*value) : json(nullptr);
}

// ---------------------------------------------------------------------------------
// Query helpers

const std::set<std::string> kAnalysisOptions = {
    "format", "threshold", "smoothing", "reference_fraction", "excluded_bins", "reference"};

std::set<std::string> with(std::set<std::string> options, std::initializer_list<const char*> more) {
  for (const char* key : more) options.insert(key);
  return options;
}

double option_number(const PointQuery& query, const std::string& key, double fallback) {
  const auto it = query.options.find(key);
  if (it == query.options.end()) return fallback;
  const char* begin = it->second.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (it->second.empty() || end != begin + it->second.size() || !std::isfinite(value)) {
    throw std::invalid_argument("query '" + key + "' = \"" + it->second.substr(0, 60) +
                                "\" must be a finite number");
  }
  return value;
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

struct DeltaOptions {
  an::NonlinearityOptions nonlinearity;
  double threshold = 0.05;
  bool linear_reference = false;  // query reference=linear: u y / L_y at the bin centres
};

DeltaOptions delta_options(const PointQuery& query) {
  DeltaOptions options;
  options.threshold = option_number(query, "threshold", 0.05);
  // the relative log-time width of the running mean of the profiles t_l is read from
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

// The keys a route varies when it varies `key` (omega carries the vibrated wall along).
std::set<std::string> varied_keys(const PointQuery& query, const std::string& key) {
  if (key == "omega" && !query.has("vibrated_wall")) return {"omega", "vibrated_wall"};
  return {key};
}

[[noreturn]] void no_match(const json& wanted, const std::set<std::string>& varied) {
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

// The points matching `wanted` outside `varied`, ordered by `order_key` (then key).
std::vector<PointSummary> select_points(const std::vector<PointSummary>& all, const json& wanted,
                                        const std::set<std::string>& varied,
                                        const std::string& order_key = "") {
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

// ---------------------------------------------------------------------------------
// Ensemble statistics from sums

double mean_of(double sum, double count) {
  return count > 0.0 ? sum / count : kNaN;
}
double error_of(double sum, double squares, double count) {
  if (count < 2.0) return kNaN;
  const double variance = std::max(0.0, (squares - sum * sum / count) / (count - 1.0));
  return std::sqrt(variance / count);
}

// The ensemble-mean v_x over every seed group but `left_out`: the sums over all groups
// minus the left-out group's (one pass over the bins per replicate).
struct VxSeries {
  std::vector<double> time;
  std::vector<std::vector<double>> mean;
};

struct VxTotals {
  std::vector<double> count;  // per row
  std::vector<double> sum;    // per row, bins each
  std::size_t bins = 0;
};

VxTotals vx_totals(const std::vector<VxGroupSums>& rows) {
  VxTotals totals;
  totals.bins = rows.empty() ? 0 : rows.front().sums.size() / kSeedGroups;
  totals.count.assign(rows.size(), 0.0);
  totals.sum.assign(rows.size() * totals.bins, 0.0);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].sums.size() != kSeedGroups * totals.bins) {
      throw std::runtime_error("aggregates: v_x group sums of unequal bin counts");
    }
    for (std::size_t g = 0; g < kSeedGroups; ++g) {
      if (rows[r].counts[g] == 0.0) continue;
      totals.count[r] += rows[r].counts[g];
      for (std::size_t b = 0; b < totals.bins; ++b) {
        totals.sum[r * totals.bins + b] += rows[r].sums[g * totals.bins + b];
      }
    }
  }
  return totals;
}

VxSeries vx_series(const std::vector<VxGroupSums>& rows, const VxTotals& totals,
                   std::optional<std::size_t> left_out) {
  VxSeries series;
  series.time.reserve(rows.size());
  series.mean.reserve(rows.size());
  const std::size_t bins = totals.bins;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const double left = left_out ? rows[r].counts[*left_out] : 0.0;
    const double count = totals.count[r] - left;
    if (!(count > 0.0)) continue;
    std::vector<double> mean(totals.sum.begin() + r * bins, totals.sum.begin() + (r + 1) * bins);
    if (left > 0.0) {
      for (std::size_t b = 0; b < bins; ++b) mean[b] -= rows[r].sums[*left_out * bins + b];
    }
    for (double& v : mean) v /= count;
    series.time.push_back(rows[r].time);
    series.mean.push_back(std::move(mean));
  }
  return series;
}

// Serves a point's time averages at the middle of their averaging windows
// (averaging_midpoint): the stored rows are stamped at the end of each sample interval.
template <typename Rows>
Rows at_midpoints(Rows rows, const PointSummary& point) {
  const double interval = point.spec.at("sample_interval").get<double>();
  for (auto& row : rows) row.time = averaging_midpoint(row.time, interval);
  return rows;
}

VxSeries vx_series(const std::vector<VxGroupSums>& rows) {
  return vx_series(rows, vx_totals(rows), std::nullopt);
}

std::set<std::size_t> groups_present(const std::vector<VxGroupSums>& rows) {
  std::set<std::size_t> groups;
  for (const auto& row : rows) {
    for (std::size_t g = 0; g < kSeedGroups; ++g) {
      if (row.counts[g] > 0.0) groups.insert(g);
    }
  }
  return groups;
}

std::int64_t seeds_of(const std::vector<VxGroupSums>& rows) {
  double most = 0.0;
  for (const auto& row : rows) {
    double count = 0.0;
    for (double c : row.counts) count += c;
    most = std::max(most, count);
  }
  return static_cast<std::int64_t>(most);
}

struct DeltaResult {
  std::optional<an::NonlinearityCurve> curve;
  std::optional<double> t_l;
};

DeltaResult delta_of(const VxSeries& series, const DeltaOptions& options, double u) {
  DeltaResult result;
  if (series.time.empty()) return result;
  try {
    an::NonlinearityOptions nonlinearity = options.nonlinearity;
    if (options.linear_reference) {
      const std::size_t bins = series.mean.front().size();
      std::vector<double> linear;
      for (std::size_t b = 0; b < bins; ++b) {
        linear.push_back(u * (static_cast<double>(b) + 0.5) / static_cast<double>(bins));
      }
      nonlinearity.reference_profile = std::move(linear);
    }
    result.curve = an::degree_of_nonlinearity(series.time, series.mean, nonlinearity);
    result.t_l = an::linearization_time(*result.curve, options.threshold);
  } catch (const std::invalid_argument&) {
    result = {};  // e.g. a zero reference profile (u = 0): Delta undefined
  }
  return result;
}

// t_l of one point from all its seeds, and its jackknife replicates.
struct LinearizationEstimate {
  std::int64_t seeds = 0;
  std::optional<double> t_l;
  double t_l_error = kNaN;
  double reached_fraction = 0.0;
  // Expected <Delta>_y of a linear profile with this ensemble's errors, at t_l (or the
  // last sample): near the threshold, t_l was set by the noise (an upper bound).
  double noise_floor = kNaN;
  // <Delta>_y of the reference window's second half against its first (see
  // NonlinearityCurve): near the threshold the "linear" reference itself still moves.
  double reference_drift = kNaN;
  // Why t_l stays out of the fit (empty: resolved), and for a reference window too near
  // t_l the run end that would resolve it (an::last_sample_for_reference).
  std::vector<an::Unresolved> unresolved;
  std::optional<double> t_end_needed;
  std::map<std::size_t, std::optional<double>> replicates;  // by left-out group
};

// The ensemble profile averaged over the smoothing window around t (the sample nearest
// t without smoothing); empty when the series has no sample there.
std::vector<double> window_mean(const VxSeries& series, double t, double smoothing) {
  std::vector<double> mean;
  std::size_t count = 0;
  const double half = 0.5 * smoothing * std::abs(t);
  for (std::size_t k = 0; k < series.time.size(); ++k) {
    if (series.time[k] < t - half || series.time[k] > t + half) continue;
    if (mean.empty()) mean.assign(series.mean[k].size(), 0.0);
    for (std::size_t b = 0; b < mean.size(); ++b) mean[b] += series.mean[k][b];
    ++count;
  }
  if (count == 0 && !series.time.empty()) {
    const auto nearest =
        std::min_element(series.time.begin(), series.time.end(),
                         [t](double a, double b) { return std::abs(a - t) < std::abs(b - t); });
    return series.mean[static_cast<std::size_t>(nearest - series.time.begin())];
  }
  for (double& v : mean) v /= static_cast<double>(count);
  return mean;
}

// The checks of a row (an::linearization_checks) and the run end it would need.
void check_linearization(LinearizationEstimate& estimate, const DeltaResult& full,
                         const DeltaOptions& options, double sample_interval) {
  if (!full.curve) return;
  std::optional<an::TimeWindow> window;
  if (!options.linear_reference) window = full.curve->reference_window;  // else a fixed reference
  estimate.unresolved = an::linearization_checks(
      estimate.t_l, estimate.noise_floor, estimate.reference_drift, window, options.threshold);
  if (std::find(estimate.unresolved.begin(), estimate.unresolved.end(),
                an::Unresolved::ReferenceWindow) == estimate.unresolved.end()) {
    return;
  }
  const auto last =
      an::last_sample_for_reference(*estimate.t_l, full.curve->time.front(), sample_interval,
                                    options.nonlinearity.reference_fraction);
  if (last) estimate.t_end_needed = *last + 0.5 * sample_interval;  // the end of that sample
}

// rows at the midpoints of their sample intervals (at_midpoints).
LinearizationEstimate linearization_of(const std::vector<VxGroupSums>& rows,
                                       const DeltaOptions& options, double u,
                                       double sample_interval) {
  LinearizationEstimate estimate;
  estimate.seeds = seeds_of(rows);
  const VxTotals totals = vx_totals(rows);
  const VxSeries all = vx_series(rows, totals, std::nullopt);
  const DeltaResult full = delta_of(all, options, u);
  estimate.t_l = full.t_l;
  if (full.curve) estimate.reference_drift = full.curve->reference_drift;
  const std::set<std::size_t> groups = groups_present(rows);
  if (groups.size() < 2) {  // nothing to leave out
    estimate.reached_fraction = kNaN;
    check_linearization(estimate, full, options, sample_interval);
    return estimate;
  }
  // The noise floor is read where t_l is decided: at t_l, or at the last sample.
  const double t_floor = full.curve ? estimate.t_l.value_or(all.time.back()) : kNaN;
  std::vector<std::vector<double>> windows;  // per replicate, the smoothed profile at t_floor
  std::vector<double> reached;
  for (std::size_t g : groups) {
    const VxSeries replicate = vx_series(rows, totals, g);
    estimate.replicates[g] = delta_of(replicate, options, u).t_l;
    if (estimate.replicates[g]) reached.push_back(*estimate.replicates[g]);
    if (full.curve) {
      std::vector<double> window = window_mean(replicate, t_floor, options.nonlinearity.smoothing);
      if (window.size() == full.curve->reference_v_x.size()) windows.push_back(std::move(window));
    }
  }
  estimate.reached_fraction =
      static_cast<double>(reached.size()) / static_cast<double>(groups.size());
  estimate.t_l_error = an::jackknife_error(reached);
  if (windows.size() >= 2) {
    std::vector<double> error(windows.front().size());
    for (std::size_t b = 0; b < error.size(); ++b) {
      std::vector<double> values;
      for (const auto& window : windows) values.push_back(window[b]);
      error[b] = an::jackknife_error(values);
    }
    try {
      estimate.noise_floor = an::nonlinearity_noise_floor(full.curve->reference_v_x, error,
                                                          options.nonlinearity.excluded_bins);
    } catch (const std::invalid_argument&) {
    }
  }
  check_linearization(estimate, full, options, sample_interval);
  return estimate;
}

// Eq. (6) fit over the usable rows with t_l > t_s; nullopt with fewer than 3.
std::optional<an::PowerLawFit> try_fit(const std::vector<double>& u,
                                       const std::vector<std::optional<double>>& t_l,
                                       const std::vector<bool>& usable, double t_s) {
  std::vector<double> u_used, t_used;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (!usable[i] || !t_l[i] || !(*t_l[i] > t_s)) continue;
    u_used.push_back(u[i]);
    t_used.push_back(*t_l[i]);
  }
  if (u_used.size() < 3) return std::nullopt;
  try {
    return an::fit_linearization_power_law(u_used, t_used, t_s);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

// A row's t_l enters the fit when it passes every check (an::linearization_checks):
// noise floor and reference drift below half the threshold, reference window starting
// at >= an::kReferenceSeparation t_l.
bool resolved(const LinearizationEstimate& row) {
  return row.unresolved.empty();
}

// The failed checks as served: their names joined by ';', null when resolved.
json unresolved_reason(const LinearizationEstimate& row) {
  if (row.unresolved.empty()) return nullptr;
  std::string reason;
  for (an::Unresolved r : row.unresolved) {
    if (!reason.empty()) reason += ';';
    reason += an::unresolved_name(r);
  }
  return reason;
}

// The fit of all seeds and its jackknife errors: replicate g leaves group g out of every
// u (the same rows in every replicate).
std::optional<an::PowerLawFit> fit_with_errors(const std::vector<double>& u,
                                               const std::vector<LinearizationEstimate>& rows,
                                               double t_s) {
  std::vector<std::optional<double>> t_l;
  std::vector<bool> usable;
  std::set<std::size_t> groups;
  for (const auto& row : rows) {
    t_l.push_back(row.t_l);
    usable.push_back(resolved(row));
    for (const auto& [g, value] : row.replicates) groups.insert(g);
  }
  auto fit = try_fit(u, t_l, usable, t_s);
  if (!fit) return fit;
  std::vector<double> A, u_l, beta;
  for (std::size_t g : groups) {
    std::vector<std::optional<double>> replicate;
    for (const auto& row : rows) {
      const auto it = row.replicates.find(g);
      replicate.push_back(it == row.replicates.end() ? row.t_l : it->second);
    }
    if (const auto refit = try_fit(u, replicate, usable, t_s)) {
      A.push_back(refit->A);
      u_l.push_back(refit->u_l);
      beta.push_back(refit->beta);
    }
  }
  fit->resamples = beta.size();
  fit->A_error = an::jackknife_error(A);
  fit->u_l_error = an::jackknife_error(u_l);
  fit->beta_error = an::jackknife_error(beta);
  return fit;
}

// ---------------------------------------------------------------------------------
// Shear-wave speed

struct ShearWaveEstimate {
  std::int64_t seeds = 0;
  std::optional<double> u_s, u_s_error, t_s, t_s_error, G, u_s_from_G;
  std::vector<double> k_used;  // the linear part of the dispersion the slope rests on
};

// Height of the doubly periodic box of a shear-wave packing: the walled cell's L_y plus
// the two wall slabs it is cut from.
double periodic_height(const ExperimentSpec& spec) {
  return spec.L_y + 2.0 * kWallThickness;
}

ExperimentSpec point_spec(const PointSummary& point) {
  json spec = point.spec;
  spec["seed"] = 1;
  spec["t_end"] = std::max(1.0, spec.value("sample_interval", 10.0));
  return spec_from_json(spec);
}

// sweep: only that sweep's jobs of the point (u_s as seeds are added: the sweeps of one
// file submitted with --seeds 4, 12, 24 hold the first 4, 12, 24 seeds).
ShearWaveEstimate shear_wave_of(Store& store, const PointSummary& point,
                                const std::optional<std::string>& sweep = std::nullopt) {
  ShearWaveEstimate estimate;
  auto series = store.read([&](SqliteDatabase& db) { return read_currents(db, point.key); });
  if (sweep) {
    const auto members =
        store.read([&](SqliteDatabase& db) { return read_sweep_jobs(db, *sweep); });
    std::erase_if(series, [&](const CurrentSeries& job) { return !members.contains(job.job_id); });
  }
  const ExperimentSpec spec = point_spec(point);
  std::vector<std::vector<std::vector<double>>> currents;
  an::RunningMean modulus;
  for (const auto& job : series) {
    if (job.current.size() >= 2 && !job.current.front().empty()) currents.push_back(job.current);
    modulus.add(job.shear_modulus);
  }
  estimate.seeds = static_cast<std::int64_t>(series.size());
  const double height = periodic_height(spec);
  const std::size_t particles = particle_count(spec.phi, spec.L_x(), height);
  if (modulus.count() > 0) {
    estimate.G = modulus.mean();
    try {
      const double rho =
          an::areal_mass_density(static_cast<double>(particles), spec.L_x() * height);
      estimate.u_s_from_G = an::shear_wave_speed_from_modulus(modulus.mean(), rho);
    } catch (const std::invalid_argument&) {
    }
  }
  if (currents.empty()) return estimate;
  try {
    const auto modes = an::transverse_current_spectra_from_currents(
        currents, particles, spec.sample_interval, spec.L_x());
    const an::ShearWaveSpeed speed = an::shear_wave_speed(modes);
    estimate.u_s = speed.u_s;
    estimate.u_s_error = speed.standard_error;
    estimate.k_used = speed.k;
    estimate.t_s = an::shear_wave_transit_time(spec.L_y, speed.u_s);
    estimate.t_s_error = *estimate.t_s * speed.standard_error / speed.u_s;
  } catch (const std::invalid_argument&) {
  }
  return estimate;
}

// t_s for a point of the shear cell: from the shear-wave point of the same phi and L_y
// with most seeds, of any aspect (a shear-wave box may be longer in x than the sheared
// cell so that more k fall in the linear part; u_s is the packing's, not the box's);
// between equal seeds the longer box. nullopt when there is none or it has no u_s yet.
std::optional<double> shear_wave_t_s(Store& store, const std::vector<PointSummary>& all,
                                     const json& values) {
  const PointSummary* best = nullptr;
  for (const auto& point : all) {
    if (point.spec.value("protocol", "shear") != "shear_wave") continue;
    bool same = true;
    for (const char* key : {"phi", "L_y"}) {
      same = same && compared_value(point.spec.at(key)) == compared_value(values.at(key));
    }
    if (!same) continue;
    const bool more =
        !best || point.with_samples > best->with_samples ||
        (point.with_samples == best->with_samples &&
         point.spec.at("aspect").get<double>() > best->spec.at("aspect").get<double>());
    if (more) best = &point;
  }
  if (!best) return std::nullopt;
  return shear_wave_of(store, *best).t_s;
}

// ---------------------------------------------------------------------------------
// Steady state (time >= t_end / 2 of each seed)

struct SteadyEstimate {
  std::size_t seeds = 0;
  an::Estimate stress;       // virial, Eq. (4)
  an::Estimate wall_stress;  // |F_x| / L_x on the walls: mean of the top's and the bottom's
  // dvy2_phase: over the jobs whose steady samples carry it (its count), empty if none.
  an::ProfileEstimate v_x, phi, dvy2, dvy2_phase;
};

// Mean over jobs of each job's time-averaged profile, with its standard error over jobs
// (for dvy2_phase, each job's average over its samples that have it).
an::ProfileEstimate steady_profile(const std::vector<SteadySums>& jobs, AggregateProfile which) {
  std::vector<an::RunningMean> bins;
  for (const auto& job : jobs) {
    if (job.samples == 0) continue;
    const AggregateLayout layout{job.bins};
    const double samples = layout.samples_of(which, job.sums, static_cast<double>(job.samples));
    if (!(samples > 0.0)) continue;
    if (bins.empty()) bins.resize(job.bins);
    if (bins.size() != job.bins) continue;
    const std::size_t first = layout.profile(which);
    for (std::size_t b = 0; b < job.bins; ++b) bins[b].add(job.sums[first + b] / samples);
  }
  an::ProfileEstimate estimate;
  for (const auto& bin : bins) {
    estimate.mean.push_back(bin.mean());
    estimate.standard_error.push_back(bin.standard_error());
    estimate.count = bin.count();
  }
  return estimate;
}

SteadyEstimate steady_of(const std::vector<SteadySums>& jobs) {
  SteadyEstimate estimate;
  an::RunningMean stress, wall_stress;
  for (const auto& job : jobs) {
    if (job.samples == 0) continue;
    const AggregateLayout layout{job.bins};
    const double samples = static_cast<double>(job.samples);
    stress.add(job.sums[layout.scalar(AggregateScalar::ShearStress)] / samples);
    // The wall stress a yield run applies, F / L_x: each wall's time average, in magnitude.
    wall_stress.add(0.5 *
                    (std::abs(job.sums[layout.scalar(AggregateScalar::WallStressTop)]) +
                     std::abs(job.sums[layout.scalar(AggregateScalar::WallStressBottom)])) /
                    samples);
  }
  estimate.seeds = stress.count();
  estimate.stress = stress.estimate();
  estimate.wall_stress = wall_stress.estimate();
  if (stress.count() == 0) estimate.stress.mean = estimate.wall_stress.mean = kNaN;
  estimate.v_x = steady_profile(jobs, AggregateProfile::VelocityX);
  estimate.phi = steady_profile(jobs, AggregateProfile::PackingFraction);
  estimate.dvy2 = steady_profile(jobs, AggregateProfile::VelocityFluctuation);
  estimate.dvy2_phase = steady_profile(jobs, AggregateProfile::VelocityFluctuationPhase);
  return estimate;
}

SteadyEstimate steady_of(Store& store, const PointSummary& point) {
  return steady_of(store.read([&](SqliteDatabase& db) { return read_steady(db, point.key); }));
}

// ---------------------------------------------------------------------------------
// Yield runs

struct YieldSeries {
  PointSummary point;
  double stress = 0.0;
  std::vector<double> time, strain;  // ensemble mean strain against time
  std::int64_t seeds = 0;
  an::StressOutcome outcome;  // from each seed's own strain
};

struct YieldData {
  std::vector<YieldSeries> series;
  an::YieldStressEstimate estimate;
};

// The yield runs of a query: the static system at the same phi, damping and geometry,
// unvibrated (Fig. 11 compares vibrated systems with the static system's sigma_0).
json yield_wanted(const PointQuery& query) {
  json wanted = query.values;
  static const json unvibrated = parameter_point(ExperimentSpec{}).spec;
  for (const char* key : {"vibrated_wall", "omega", "amplitude"}) wanted[key] = unvibrated.at(key);
  wanted["mode"] = "stress";
  wanted["u"] = 0.0;
  return wanted;
}

// One run per seed of the point: its longest job (finished when that job completed),
// and the largest |strain| over all its jobs (they share one trajectory).
std::vector<an::YieldRun> seed_runs(const std::vector<JobStrain>& jobs, double stress) {
  std::vector<an::YieldRun> runs;
  for (const auto& job : jobs) {  // by seed, the longest first
    if (!runs.empty() && runs.back().seed == job.seed) {
      runs.back().max_abs_strain = std::max(runs.back().max_abs_strain, job.run.max_abs_strain);
      continue;
    }
    an::YieldRun run = job.run;
    run.stress = stress;
    run.finished = job.state == to_string(JobState::Completed);
    runs.push_back(std::move(run));
  }
  return runs;
}

YieldData yield_data(Store& store, const std::vector<PointSummary>& all, const json& wanted) {
  YieldData data;
  std::vector<an::StressOutcome> outcomes;
  for (const auto& point : select_points(all, wanted, {"stress"}, "stress")) {
    YieldSeries series;
    series.point = point;
    series.stress = point.spec.at("stress").get<double>();
    const auto rows = store.read([&](SqliteDatabase& db) { return read_ensemble(db, point.key); });
    for (const auto& row : rows) {
      const AggregateLayout layout{row.bins};
      series.time.push_back(row.time);
      series.strain.push_back(mean_of(row.sums[layout.scalar(AggregateScalar::Strain)],
                                      static_cast<double>(row.seeds)));
      series.seeds = std::max(series.seeds, row.seeds);
    }
    const auto jobs =
        store.read([&](SqliteDatabase& db) { return read_job_strains(db, point.key); });
    series.outcome = an::classify_stress(series.stress, seed_runs(jobs, series.stress));
    outcomes.push_back(series.outcome);
    data.series.push_back(std::move(series));
  }
  data.estimate = an::yield_stress(outcomes);
  return data;
}

// sigma_0, its bracket and the stresses left open, as every route that serves sigma_0 shows them.
void put_yield_estimate(json& body, const an::YieldStressEstimate& estimate) {
  body["sigma_0"] = number(estimate.sigma_0);
  body["largest_stopped"] = number(estimate.largest_stopped);
  body["smallest_flowed"] = number(estimate.smallest_flowed);
  body["open_stresses"] = estimate.open_stresses;
  body["consistent"] = estimate.consistent;
}

// Top-level seeds (smallest row's) and in_progress (any row's).
void summarise(json& body, const std::vector<std::int64_t>& seeds, bool in_progress) {
  body["seeds"] = seeds.empty() ? 0 : *std::min_element(seeds.begin(), seeds.end());
  body["in_progress"] = in_progress;
}

// ---------------------------------------------------------------------------------
// Routes

Answer points_route(Store& store, const QueryParams& params, bool& csv) {
  const PointQuery query = parse_point_query(params, {"format", "sweep"});
  csv = wants_csv(query);
  std::optional<std::string> sweep;
  if (query.options.contains("sweep")) sweep = query.options.at("sweep");
  const auto points = store.read([&](SqliteDatabase& db) { return read_points(db, sweep); });
  Answer answer;
  answer.body["points"] = json::array();
  std::vector<std::string> spec_keys;
  for (const auto& item : query.values.items()) spec_keys.push_back(item.key());
  answer.header = {"key", "seeds", "completed", "in_progress"};
  answer.header.insert(answer.header.end(), spec_keys.begin(), spec_keys.end());
  for (const auto& point : points) {
    if (!point_matches(point.spec, query.given, {})) continue;
    answer.body["points"].push_back({{"key", point.key},
                                     {"spec", point.spec},
                                     {"seeds", point.jobs},
                                     {"completed", point.completed},
                                     {"in_progress", point.in_progress}});
    std::vector<json> row = {point.key, point.jobs, point.completed, point.in_progress};
    for (const auto& key : spec_keys) row.push_back(point.spec.value(key, json(nullptr)));
    answer.rows.push_back(std::move(row));
  }
  return answer;
}

const PointSummary& single_point(const std::vector<PointSummary>& all, const json& wanted,
                                 std::vector<PointSummary>& storage) {
  storage = select_points(all, wanted, {});
  if (storage.empty()) no_match(wanted, {});
  // Points that differ only in what the query leaves open (sample_interval): most seeds.
  return *std::max_element(storage.begin(), storage.end(), [](const auto& a, const auto& b) {
    return a.with_samples < b.with_samples;
  });
}

Answer profiles_route(Store& store, const QueryParams& params, bool& csv) {
  const PointQuery query = parse_point_query(params, {"format", "times"});
  csv = wants_csv(query);
  require_key(query, "phi");
  std::vector<double> asked;
  if (query.options.contains("times")) {
    const std::string& text = query.options.at("times");
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t comma = std::min(text.find(',', start), text.size());
      const std::string item = text.substr(start, comma - start);
      const char* begin = item.c_str();
      char* end = nullptr;
      const double t = std::strtod(begin, &end);
      if (item.empty() || end != begin + item.size() || !std::isfinite(t)) {
        throw std::invalid_argument("query 'times' = \"" + text.substr(0, 100) + "\": \"" +
                                    item.substr(0, 40) + "\" is not a number");
      }
      asked.push_back(t);
      start = comma + 1;
    }
  }
  const auto all = all_points(store);
  std::vector<PointSummary> storage;
  const PointSummary& point = single_point(all, query.values, storage);
  const auto rows = at_midpoints(
      store.read([&](SqliteDatabase& db) { return read_ensemble(db, point.key); }), point);
  const double u = point.spec.at("u").get<double>();
  const double L_y = point.spec.at("L_y").get<double>();
  const double scale = u != 0.0 ? u : 1.0;

  Answer answer;
  answer.body["point"] = point.spec;
  answer.body["key"] = point.key;
  answer.body["seeds"] = point.with_samples;
  answer.body["in_progress"] = point.in_progress;
  answer.body["u"] = u;
  answer.body["L_y"] = L_y;
  answer.body["curves"] = json::array();
  const std::size_t bins = rows.empty() ? 0 : rows.front().bins;
  json centres = json::array();
  for (std::size_t b = 0; b < bins; ++b) {
    centres.push_back((static_cast<double>(b) + 0.5) / static_cast<double>(bins));
  }
  answer.body["y_over_L_y"] = centres;
  answer.header = {"time",       "seeds",           "y_over_L_y", "v_x_over_u", "v_x_over_u_error",
                   "phi",        "phi_error",       "dvy2",       "dvy2_error", "phase_seeds",
                   "dvy2_phase", "dvy2_phase_error"};
  if (rows.empty()) return answer;
  if (asked.empty()) {
    for (double fraction : {0.025, 0.05, 0.1, 1.0}) asked.push_back(fraction * rows.back().time);
  }
  std::set<std::int64_t> shown;
  for (double t : asked) {
    const auto nearest = std::min_element(
        rows.begin(), rows.end(),
        [t](const auto& a, const auto& b) { return std::abs(a.time - t) < std::abs(b.time - t); });
    if (!shown.insert(nearest->index).second) continue;
    const EnsembleSums& row = *nearest;
    const AggregateLayout layout{row.bins};
    const double n = static_cast<double>(row.seeds);
    const double phase_seeds =
        layout.samples_of(AggregateProfile::VelocityFluctuationPhase, row.sums, n);
    json curve = {{"time", row.time},
                  {"index", row.index},
                  {"seeds", row.seeds},
                  {"phase_seeds", phase_seeds}};
    auto profile = [&](AggregateProfile p, double divide, const char* name) {
      const double count = layout.samples_of(p, row.sums, n);
      json mean = json::array(), error = json::array();
      for (std::size_t b = 0; b < row.bins; ++b) {
        const std::size_t i = layout.profile(p) + b;
        mean.push_back(number(mean_of(row.sums[i], count) / divide));
        error.push_back(number(error_of(row.sums[i], row.squares[i], count) / divide));
      }
      curve[name] = mean;
      curve[std::string(name) + "_error"] = error;
    };
    profile(AggregateProfile::VelocityX, scale, "v_x_over_u");
    profile(AggregateProfile::PackingFraction, 1.0, "phi");
    profile(AggregateProfile::VelocityFluctuation, 1.0, "dvy2");
    profile(AggregateProfile::VelocityFluctuationPhase, 1.0, "dvy2_phase");
    for (std::size_t b = 0; b < row.bins; ++b) {
      answer.rows.push_back({row.time, row.seeds, centres[b], curve["v_x_over_u"][b],
                             curve["v_x_over_u_error"][b], curve["phi"][b], curve["phi_error"][b],
                             curve["dvy2"][b], curve["dvy2_error"][b], phase_seeds,
                             curve["dvy2_phase"][b], curve["dvy2_phase_error"][b]});
    }
    answer.body["curves"].push_back(std::move(curve));
  }
  return answer;
}

Answer nonlinearity_route(Store& store, const QueryParams& params, bool& csv) {
  const PointQuery query = parse_point_query(params, with(kAnalysisOptions, {"vary"}));
  csv = wants_csv(query);
  require_key(query, "phi");
  const std::string vary = option_word(query, "vary", "u", {"u", "omega"});
  const DeltaOptions options = delta_options(query);
  const std::set<std::string> varied = varied_keys(query, vary);
  const auto points = select_points(all_points(store), query.values, varied, vary);
  if (points.empty()) no_match(query.values, varied);
  const bool with_wall = varied.contains("vibrated_wall");

  Answer answer;
  answer.body["threshold"] = options.threshold;
  answer.body["vary"] = vary;
  answer.body["series"] = json::array();
  answer.header = {vary};
  if (with_wall) answer.header.push_back("vibrated_wall");
  const std::vector<const char*> per_time = {"delta", "smoothed_delta", "signed_delta",
                                             "smoothed_signed_delta"};
  answer.header.insert(answer.header.end(), {"seeds", "time"});
  answer.header.insert(answer.header.end(), per_time.begin(), per_time.end());
  answer.header.insert(answer.header.end(), {"t_l", "raw_t_l"});
  std::vector<std::int64_t> seeds;
  bool in_progress = false;
  for (const auto& point : points) {
    const auto rows = at_midpoints(
        store.read([&](SqliteDatabase& db) { return read_vx_groups(db, point.key); }), point);
    const DeltaResult delta = delta_of(vx_series(rows), options, point.spec.at("u").get<double>());
    json series = {{vary, point.spec.at(vary)}};
    if (with_wall) series["vibrated_wall"] = point.spec.at("vibrated_wall");
    series["point"] = point.spec;
    series["key"] = point.key;
    series["seeds"] = seeds_of(rows);
    series["in_progress"] = point.in_progress;
    series["time"] = delta.curve ? json(delta.curve->time) : json::array();
    const auto values_of = [&](const std::vector<double>& values) {
      json served = json::array();
      for (double d : values) served.push_back(number(d));
      return served;
    };
    for (const char* name : per_time) series[name] = json::array();
    if (delta.curve) {
      series["delta"] = values_of(delta.curve->delta);
      series["smoothed_delta"] = values_of(delta.curve->smoothed_delta);
      series["signed_delta"] = values_of(delta.curve->signed_delta);
      series["smoothed_signed_delta"] = values_of(delta.curve->smoothed_signed_delta);
    }
    series["t_l"] = number(delta.t_l);
    // The same threshold on the unsmoothed per-sample curve (`delta`), for comparison.
    series["raw_t_l"] = delta.curve ? number(an::linearization_time(
                                          delta.curve->time, delta.curve->delta, options.threshold))
                                    : json(nullptr);
    series["reference_window"] = delta.curve ? json::array({delta.curve->reference_window.t_start,
                                                            delta.curve->reference_window.t_end})
                                             : json(nullptr);
    series["reference_drift"] = delta.curve ? number(delta.curve->reference_drift) : json(nullptr);
    if (delta.curve) {
      for (std::size_t i = 0; i < delta.curve->time.size(); ++i) {
        std::vector<json> row = {point.spec.at(vary)};
        if (with_wall) row.push_back(point.spec.at("vibrated_wall"));
        row.insert(row.end(), {series["seeds"], delta.curve->time[i]});
        for (const char* name : per_time) row.push_back(series[name][i]);
        row.insert(row.end(), {series["t_l"], series["raw_t_l"]});
        answer.rows.push_back(std::move(row));
      }
    }
    seeds.push_back(series["seeds"].get<std::int64_t>());
    in_progress = in_progress || point.in_progress;
    answer.body["series"].push_back(std::move(series));
  }
  summarise(answer.body, seeds, in_progress);
  return answer;
}

// t_l with its jackknife error for every point matching the query but `vary`.
struct TlTable {
  std::vector<PointSummary> points;
  std::vector<LinearizationEstimate> rows;
};

TlTable tl_table(Store& store, const std::vector<PointSummary>& all, const PointQuery& query,
                 const std::string& vary, const DeltaOptions& options) {
  TlTable table;
  for (const auto& point : select_points(all, query.values, {vary}, vary)) {
    if (!(point.spec.at(vary).get<double>() > 0.0)) continue;  // u = 0, b_n = 0: no t_l(u), 1/b_n
    table.points.push_back(point);
  }
  if (table.points.empty()) no_match(query.values, {vary});
  const auto groups = store.read([&](SqliteDatabase& db) {
    std::vector<std::vector<VxGroupSums>> all_rows;
    for (const auto& point : table.points) all_rows.push_back(read_vx_groups(db, point.key));
    return all_rows;
  });
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const PointSummary& point = table.points[i];
    table.rows.push_back(linearization_of(at_midpoints(groups[i], point), options,
                                          point.spec.at("u").get<double>(),
                                          point.spec.at("sample_interval").get<double>()));
  }
  return table;
}

Answer tl_route(Store& store, const QueryParams& params, bool& csv) {
  const PointQuery query = parse_point_query(params, with(kAnalysisOptions, {"t_s"}));
  csv = wants_csv(query);
  require_key(query, "phi");
  const DeltaOptions options = delta_options(query);
  const auto all = all_points(store);
  const TlTable table = tl_table(store, all, query, "u", options);

  std::optional<double> t_s;
  std::string t_s_source = "assumed_zero";
  if (query.options.contains("t_s")) {
    t_s = option_number(query, "t_s", 0.0);
    t_s_source = "query";
  } else if ((t_s = shear_wave_t_s(store, all, query.values))) {
    t_s_source = "shear_wave";
  }
  const double t_s_fit = t_s.value_or(0.0);
  std::vector<double> u;
  for (const auto& point : table.points) u.push_back(point.spec.at("u").get<double>());
  const auto fit = fit_with_errors(u, table.rows, t_s_fit);

  Answer answer;
  answer.body["t_s"] = number(t_s);
  answer.body["threshold"] = options.threshold;
  answer.body["rows"] = json::array();
  json fit_json = nullptr;
  if (fit) {
    fit_json = {{"A", number(fit->A)},       {"A_error", number(fit->A_error)},
                {"beta", number(fit->beta)}, {"beta_error", number(fit->beta_error)},
                {"u_l", number(fit->u_l)},   {"u_l_error", number(fit->u_l_error)},
                {"points", fit->points},     {"t_s", t_s_fit},
                {"t_s_source", t_s_source}};
  }
  answer.body["fit"] = fit_json;
  answer.header = {"u",
                   "seeds",
                   "in_progress",
                   "t_l",
                   "t_l_error",
                   "t_s",
                   "reached_fraction",
                   "A",
                   "beta",
                   "beta_error",
                   "u_l",
                   "u_l_error",
                   "noise_floor",
                   "resolved",
                   "reference_drift"};
  answer.header.insert(answer.header.end(), {"unresolved_reason", "t_end_needed"});
  std::vector<std::int64_t> seeds;
  bool in_progress = false;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& row = table.rows[i];
    const json entry = {{"u", u[i]},
                        {"seeds", row.seeds},
                        {"in_progress", table.points[i].in_progress},
                        {"t_l", number(row.t_l)},
                        {"t_l_error", number(row.t_l_error)},
                        {"t_s", number(t_s)},
                        {"reached_fraction", number(row.reached_fraction)},
                        {"noise_floor", number(row.noise_floor)},
                        {"reference_drift", number(row.reference_drift)},
                        {"resolved", resolved(row)},
                        {"unresolved_reason", unresolved_reason(row)},
                        {"t_end_needed", number(row.t_end_needed)}};
    auto fitted = [&](const char* key) { return fit ? fit_json.at(key) : json(nullptr); };
    answer.rows.push_back({u[i], row.seeds, entry["in_progress"], entry["t_l"], entry["t_l_error"],
                           entry["t_s"], entry["reached_fraction"], fitted("A"), fitted("beta"),
                           fitted("beta_error"), fitted("u_l"), fitted("u_l_error"),
                           entry["noise_floor"], entry["resolved"], entry["reference_drift"],
                           entry["unresolved_reason"], entry["t_end_needed"]});
    answer.body["rows"].push_back(entry);
    seeds.push_back(row.seeds);
    in_progress = in_progress || table.points[i].in_progress;
  }
  summarise(answer.body, seeds, in_progress);
  return answer;
}

Answer tl_vary_route(Store& store, const QueryParams& params, bool& csv, const std::string& vary) {
  const PointQuery query = parse_point_query(params, kAnalysisOptions);
  csv = wants_csv(query);
  if (vary == "b_n") require_key(query, "phi");
  const DeltaOptions options = delta_options(query);
  const TlTable table = tl_table(store, all_points(store), query, vary, options);
  Answer answer;
  answer.body["threshold"] = options.threshold;
  answer.body["rows"] = json::array();
  answer.header = {vary};
  if (vary == "b_n") answer.header.push_back("inverse_b_n");
  for (const char* column : {"seeds", "in_progress", "t_l", "t_l_error", "noise_floor",
                             "reference_drift", "resolved", "unresolved_reason", "t_end_needed"}) {
    answer.header.push_back(column);
  }
  std::vector<std::int64_t> seeds;
  bool in_progress = false;
  std::vector<double> x, y;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& row = table.rows[i];
    const double value = table.points[i].spec.at(vary).get<double>();
    json entry = {{vary, value}};
    if (vary == "b_n") entry["inverse_b_n"] = 1.0 / value;
    entry["seeds"] = row.seeds;
    entry["in_progress"] = table.points[i].in_progress;
    entry["t_l"] = number(row.t_l);
    entry["t_l_error"] = number(row.t_l_error);
    entry["noise_floor"] = number(row.noise_floor);
    entry["reference_drift"] = number(row.reference_drift);
    entry["resolved"] = resolved(row);
    entry["unresolved_reason"] = unresolved_reason(row);
    entry["t_end_needed"] = number(row.t_end_needed);
    std::vector<json> csv_row;
    for (const auto& column : answer.header) csv_row.push_back(entry.at(column));
    answer.rows.push_back(std::move(csv_row));
    answer.body["rows"].push_back(std::move(entry));
    if (resolved(row) && row.t_l && *row.t_l > 0.0) {  // as the Eq. (6) fit: resolved rows only
      x.push_back(1.0 / value);
      y.push_back(*row.t_l);
    }
    seeds.push_back(row.seeds);
    in_progress = in_progress || table.points[i].in_progress;
  }
  if (vary == "b_n") {
    answer.body["slope"] = nullptr;
    answer.body["slope_error"] = nullptr;
    if (x.size() >= 2) {
      try {
        const an::LinearFit fit = an::log_log_slope(x, y);
        answer.body["slope"] = number(fit.slope);
        answer.body["slope_error"] = number(fit.slope_error);
      } catch (const std::invalid_argument&) {
      }
    }
  }
  summarise(answer.body, seeds, in_progress);
  return answer;
}

Answer stress_route(Store& store, const QueryParams& params, bool& csv) {
  const PointQuery query = parse_point_query(params, {"format", "vary"});
  csv = wants_csv(query);
  require_key(query, "phi");
  const std::string vary = option_word(query, "vary", "u", {"u", "omega"});
  const std::set<std::string> varied = varied_keys(query, vary);
  const auto all = all_points(store);
  const auto points = select_points(all, query.values, varied, vary);
  if (points.empty()) no_match(query.values, varied);
  const bool with_wall = varied.contains("vibrated_wall");
  const YieldData yield = yield_data(store, all, yield_wanted(query));

  Answer answer;
  answer.body["vary"] = vary;
  put_yield_estimate(answer.body, yield.estimate);
  answer.body["rows"] = json::array();
  answer.header = {vary};
  if (with_wall) answer.header.push_back("vibrated_wall");
  for (const char* column : {"stress", "stress_error", "seeds", "in_progress", "sigma_0",
                             "wall_stress", "wall_stress_error"}) {
    answer.header.push_back(column);
  }
  std::vector<std::int64_t> seeds;
  bool in_progress = false;
  for (const auto& point : points) {
    const SteadyEstimate steady = steady_of(store, point);
    json entry = {{vary, point.spec.at(vary)}};
    if (with_wall) entry["vibrated_wall"] = point.spec.at("vibrated_wall");
    entry["stress"] = number(steady.stress.mean);
    entry["stress_error"] = number(steady.stress.standard_error);
    entry["wall_stress"] = number(steady.wall_stress.mean);
    entry["wall_stress_error"] = number(steady.wall_stress.standard_error);
    entry["seeds"] = steady.seeds;
    entry["in_progress"] = point.in_progress;
    std::vector<json> row;
    for (const auto& column : answer.header) {
      row.push_back(column == "sigma_0" ? answer.body["sigma_0"] : entry.at(column));
    }
    answer.rows.push_back(std::move(row));
    answer.body["rows"].push_back(std::move(entry));
    seeds.push_back(static_cast<std::int64_t>(steady.seeds));
    in_progress = in_progress || point.in_progress;
  }
  summarise(answer.body, seeds, in_progress);
  return answer;
}

Answer strain_route(Store& store, const QueryParams& params, bool& csv) {
  const PointQuery query = parse_point_query(params, {"format"});
  csv = wants_csv(query);
  require_key(query, "phi");
  json wanted = query.values;
  if (!query.has("mode")) wanted["mode"] = "stress";
  const YieldData yield = yield_data(store, all_points(store), wanted);
  if (yield.series.empty()) no_match(wanted, {"stress"});
  Answer answer;
  put_yield_estimate(answer.body, yield.estimate);
  const an::YieldCriterion criterion;
  answer.body["criterion"] = {{"strain_threshold", criterion.strain_threshold},
                              {"late_fraction", an::kYieldLateFraction},
                              {"horizon", criterion.horizon},
                              {"min_late_samples", criterion.min_late_samples}};
  answer.body["series"] = json::array();
  answer.header = {"stress", "seeds",       "outcome",       "time",
                   "strain", "flows_seeds", "stopped_seeds", "undecided_seeds"};
  std::vector<std::int64_t> seeds;
  bool in_progress = false;
  for (const auto& series : yield.series) {
    const an::StressOutcome& outcome = series.outcome;
    const std::string word = an::to_string(outcome.outcome);
    json strain = json::array();
    for (double s : series.strain) strain.push_back(number(s));
    json seed_outcomes = json::array();
    for (const auto& seed : outcome.seeds) {
      seed_outcomes.push_back({{"seed", seed.seed},
                               {"outcome", an::to_string(seed.outcome)},
                               {"final_strain", number(seed.final_strain)},
                               {"late_strain_rate", number(seed.late_strain_rate)},
                               {"rate_bound", number(seed.rate_bound)}});
    }
    answer.body["series"].push_back({{"stress", series.stress},
                                     {"key", series.point.key},
                                     {"seeds", series.seeds},
                                     {"in_progress", series.point.in_progress},
                                     {"time", series.time},
                                     {"strain", strain},
                                     {"outcome", word},
                                     {"flows_seeds", outcome.flows},
                                     {"stopped_seeds", outcome.stopped},
                                     {"undecided_seeds", outcome.undecided},
                                     {"seed_outcomes", std::move(seed_outcomes)}});
    for (std::size_t i = 0; i < series.time.size(); ++i) {
      answer.rows.push_back({series.stress, series.seeds, word, series.time[i], strain[i],
                             outcome.flows, outcome.stopped, outcome.undecided});
    }
    seeds.push_back(series.seeds);
    in_progress = in_progress || series.point.in_progress;
  }
  summarise(answer.body, seeds, in_progress);
  return answer;
}

// The steady profile's shape for Delta T_0: <Delta>_y of the steady <v_x(y)>_t against
// the linear profile u y / L_y at the bin centres, and its noise floor.
struct SteadyShape {
  double nonlinearity = kNaN;
  double noise_floor = kNaN;
  std::optional<bool> nonlinear;  // unset: u = 0 or not resolved (floor >= threshold / 2)
};

SteadyShape steady_shape(const SteadyEstimate& steady, double u, const DeltaOptions& options) {
  SteadyShape shape;
  const std::size_t bins = steady.v_x.mean.size();
  if (u == 0.0 || bins == 0) return shape;
  std::vector<double> linear;
  for (std::size_t b = 0; b < bins; ++b) {
    linear.push_back(u * (static_cast<double>(b) + 0.5) / static_cast<double>(bins));
  }
  const std::size_t excluded = options.nonlinearity.excluded_bins;
  try {
    shape.nonlinearity = an::mean_nonlinearity(steady.v_x.mean, linear, excluded);
    shape.noise_floor = an::nonlinearity_noise_floor(linear, steady.v_x.standard_error, excluded);
  } catch (const std::invalid_argument&) {
    return shape;  // too few bins
  }
  if (shape.noise_floor < 0.5 * options.threshold) {
    shape.nonlinear = shape.nonlinearity >= options.threshold;
  }
  return shape;
}

json threshold_json(const an::TemperatureThreshold& threshold) {
  return {{"largest_linear", number(threshold.largest_linear)},
          {"smallest_nonlinear", number(threshold.smallest_nonlinear)},
          {"consistent", threshold.consistent}};
}

// Delta T per vibrated point from both temperature definitions (dvy2: variance over each
// sample interval; dvy2_phase: about the mean at the same vibration phase), each with
// and without the hot wall's own bin, and the Delta T_0 bracket from the steady profiles'
// shapes.
Answer delta_t_route(Store& store, const QueryParams& params, bool& csv) {
  const PointQuery query = parse_point_query(params, {"format", "threshold", "excluded_bins"});
  csv = wants_csv(query);
  require_key(query, "phi");
  const DeltaOptions options = delta_options(query);
  const std::set<std::string> varied = varied_keys(query, "omega");
  const auto points = select_points(all_points(store), query.values, varied, "omega");
  if (points.empty()) no_match(query.values, varied);
  Answer answer;
  answer.body["rows"] = json::array();
  answer.header = {"omega",
                   "vibrated_wall",
                   "delta_T",
                   "delta_T_error",
                   "seeds",
                   "in_progress",
                   "delta_T_with_wall_bin",
                   "delta_T_with_wall_bin_error",
                   "phase_seeds",
                   "delta_T_phase",
                   "delta_T_phase_error",
                   "delta_T_phase_with_wall_bin",
                   "delta_T_phase_with_wall_bin_error",
                   "nonlinearity",
                   "nonlinearity_noise_floor",
                   "shape"};
  std::vector<std::int64_t> seeds;
  std::vector<an::ProfileShapePoint> shapes_old, shapes_phase;
  bool in_progress = false;
  for (const auto& point : points) {
    const SteadyEstimate steady = steady_of(store, point);
    const VibratedWall wall =
        parse_vibrated_wall(point.spec.at("vibrated_wall").get<std::string>());
    auto difference = [&](const an::ProfileEstimate& profile, bool with_wall_bin) {
      an::Estimate delta{kNaN, kNaN, profile.count};
      if (profile.count == 0 || profile.mean.empty()) return delta;
      an::TemperatureDifferenceOptions choice;
      choice.include_hot_wall_bin = with_wall_bin;
      try {
        delta = an::temperature_difference(profile, an::hot_wall(wall), choice);
      } catch (const std::invalid_argument&) {  // too few bins
      }
      return delta;
    };
    const an::Estimate old_delta = difference(steady.dvy2, false);
    const an::Estimate old_with_bin = difference(steady.dvy2, true);
    const an::Estimate phase_delta = difference(steady.dvy2_phase, false);
    const an::Estimate phase_with_bin = difference(steady.dvy2_phase, true);
    const SteadyShape shape = steady_shape(steady, point.spec.at("u").get<double>(), options);
    if (shape.nonlinear) {
      shapes_old.push_back({old_delta.mean, *shape.nonlinear});
      shapes_phase.push_back({phase_delta.mean, *shape.nonlinear});
    }
    const json entry = {
        {"omega", point.spec.at("omega")},
        {"vibrated_wall", point.spec.at("vibrated_wall")},
        {"delta_T", number(old_delta.mean)},
        {"delta_T_error", number(old_delta.standard_error)},
        {"seeds", steady.seeds},
        {"in_progress", point.in_progress},
        {"delta_T_with_wall_bin", number(old_with_bin.mean)},
        {"delta_T_with_wall_bin_error", number(old_with_bin.standard_error)},
        {"phase_seeds", steady.dvy2_phase.count},
        {"delta_T_phase", number(phase_delta.mean)},
        {"delta_T_phase_error", number(phase_delta.standard_error)},
        {"delta_T_phase_with_wall_bin", number(phase_with_bin.mean)},
        {"delta_T_phase_with_wall_bin_error", number(phase_with_bin.standard_error)},
        {"nonlinearity", number(shape.nonlinearity)},
        {"nonlinearity_noise_floor", number(shape.noise_floor)},
        {"shape",
         shape.nonlinear ? json(*shape.nonlinear ? "nonlinear" : "linear") : json("unresolved")}};
    std::vector<json> row;
    for (const auto& column : answer.header) row.push_back(entry.at(column));
    answer.rows.push_back(std::move(row));
    answer.body["rows"].push_back(entry);
    seeds.push_back(static_cast<std::int64_t>(steady.seeds));
    in_progress = in_progress || point.in_progress;
  }
  answer.body["threshold"] = options.threshold;
  answer.body["delta_T_0"] = {
      {"dvy2_phase", threshold_json(an::temperature_threshold(shapes_phase))},
      {"dvy2", threshold_json(an::temperature_threshold(shapes_old))}};
  summarise(answer.body, seeds, in_progress);
  return answer;
}

// Time-averaged (t >= t_end / 2 of each seed) ensemble profiles, one per value of the
// varied key (Figs. 8, 9 and 12).
Answer steady_profiles_route(Store& store, const QueryParams& params, bool& csv) {
  const PointQuery query = parse_point_query(params, {"format", "vary"});
  csv = wants_csv(query);
  require_key(query, "phi");
  const std::string vary = option_word(query, "vary", "omega", {"u", "omega"});
  const std::set<std::string> varied = varied_keys(query, vary);
  const auto points = select_points(all_points(store), query.values, varied, vary);
  if (points.empty()) no_match(query.values, varied);
  const bool with_wall = varied.contains("vibrated_wall");

  Answer answer;
  answer.body["vary"] = vary;
  answer.body["curves"] = json::array();
  answer.header = {vary};
  if (with_wall) answer.header.push_back("vibrated_wall");
  if (vary != "u") answer.header.push_back("u");
  for (const char* column :
       {"seeds", "y_over_L_y", "v_x_over_u", "v_x_over_u_error", "phi", "phi_error", "dvy2",
        "dvy2_error", "phase_seeds", "dvy2_phase", "dvy2_phase_error"}) {
    answer.header.push_back(column);
  }
  std::vector<std::int64_t> seeds;
  bool in_progress = false;
  for (const auto& point : points) {
    const SteadyEstimate steady = steady_of(store, point);
    const double u = point.spec.at("u").get<double>();
    const double scale = u != 0.0 ? u : 1.0;
    json curve = {{vary, point.spec.at(vary)},
                  {"u", u},
                  {"point", point.spec},
                  {"key", point.key},
                  {"seeds", steady.seeds},
                  {"phase_seeds", steady.dvy2_phase.count},
                  {"in_progress", point.in_progress}};
    if (with_wall) curve["vibrated_wall"] = point.spec.at("vibrated_wall");
    const std::size_t bins = steady.v_x.mean.size();
    json centres = json::array();
    for (std::size_t b = 0; b < bins; ++b) {
      centres.push_back((static_cast<double>(b) + 0.5) / static_cast<double>(bins));
    }
    curve["y_over_L_y"] = centres;
    // A profile no job has (dvy2_phase of older samples) is all null.
    auto put = [&](const an::ProfileEstimate& profile, double divide, const std::string& name) {
      const bool present = profile.mean.size() == bins;
      json mean = json::array(), error = json::array();
      for (std::size_t b = 0; b < bins; ++b) {
        mean.push_back(present ? number(profile.mean[b] / divide) : json(nullptr));
        error.push_back(present ? number(profile.standard_error[b] / divide) : json(nullptr));
      }
      curve[name] = mean;
      curve[name + "_error"] = error;
    };
    put(steady.v_x, scale, "v_x_over_u");
    put(steady.phi, 1.0, "phi");
    put(steady.dvy2, 1.0, "dvy2");
    put(steady.dvy2_phase, 1.0, "dvy2_phase");
    for (std::size_t b = 0; b < bins; ++b) {
      std::vector<json> row = {point.spec.at(vary)};
      if (with_wall) row.push_back(point.spec.at("vibrated_wall"));
      if (vary != "u") row.push_back(u);
      row.insert(row.end(), {steady.seeds, centres[b]});
      for (const char* name :
           {"v_x_over_u", "v_x_over_u_error", "phi", "phi_error", "dvy2", "dvy2_error"}) {
        row.push_back(curve[name][b]);
      }
      row.push_back(steady.dvy2_phase.count);
      for (const char* name : {"dvy2_phase", "dvy2_phase_error"}) row.push_back(curve[name][b]);
      answer.rows.push_back(std::move(row));
    }
    seeds.push_back(static_cast<std::int64_t>(steady.seeds));
    in_progress = in_progress || point.in_progress;
    answer.body["curves"].push_back(std::move(curve));
  }
  summarise(answer.body, seeds, in_progress);
  return answer;
}

Answer ts_route(Store& store, const QueryParams& params, bool& csv) {
  const PointQuery query = parse_point_query(params, {"format", "sweep"});
  csv = wants_csv(query);
  json wanted = query.given;
  wanted["protocol"] = "shear_wave";
  std::optional<std::string> sweep;
  if (query.options.contains("sweep")) sweep = query.options.at("sweep");
  const auto points = select_points(
      store.read([&](SqliteDatabase& db) { return read_points(db, sweep); }), wanted, {}, "phi");
  if (points.empty()) no_match(wanted, {});
  Answer answer;
  answer.body["rows"] = json::array();
  answer.header = {"phi", "L_y", "seeds",      "in_progress", "u_s",       "u_s_error",
                   "t_s", "G",   "u_s_from_G", "aspect",      "t_s_error", "k_used"};
  std::vector<std::int64_t> seeds;
  bool in_progress = false;
  for (const auto& point : points) {
    const ShearWaveEstimate estimate = shear_wave_of(store, point, sweep);
    json entry = {{"phi", point.spec.at("phi")},
                  {"L_y", point.spec.at("L_y")},
                  {"key", point.key},
                  {"seeds", estimate.seeds},
                  {"in_progress", point.in_progress},
                  {"u_s", number(estimate.u_s)},
                  {"u_s_error", number(estimate.u_s_error)},
                  {"t_s", number(estimate.t_s)},
                  {"G", number(estimate.G)},
                  {"u_s_from_G", number(estimate.u_s_from_G)},
                  {"aspect", point.spec.at("aspect")},
                  {"t_s_error", number(estimate.t_s_error)},
                  {"k_used", estimate.k_used}};
    std::vector<json> row;
    for (const auto& column : answer.header) row.push_back(entry.at(column));
    answer.rows.push_back(std::move(row));
    answer.body["rows"].push_back(std::move(entry));
    seeds.push_back(estimate.seeds);
    in_progress = in_progress || point.in_progress;
  }
  summarise(answer.body, seeds, in_progress);
  return answer;
}

}  // namespace

AggregateResponse answer_aggregate(Store& store, const std::string& route,
                                   const QueryParams& params) {
  if (route == "tables/tg") return answer_glass_table(store, params);  // glass_route.hpp
  using Route = std::function<Answer(Store&, const QueryParams&, bool&)>;
  static const std::map<std::string, Route> routes = {
      {"points", points_route},
      {"curves/profiles", profiles_route},
      {"curves/nonlinearity", nonlinearity_route},
      {"curves/strain", strain_route},
      {"curves/steady_profiles", steady_profiles_route},
      {"tables/tl", tl_route},
      {"tables/tl_phi",
       [](Store& s, const QueryParams& p, bool& c) { return tl_vary_route(s, p, c, "phi"); }},
      {"tables/tl_bn",
       [](Store& s, const QueryParams& p, bool& c) { return tl_vary_route(s, p, c, "b_n"); }},
      {"tables/stress", stress_route},
      {"tables/delta_t", delta_t_route},
      {"tables/ts", ts_route},
  };
  if (auto couette = answer_couette(store, route, params)) return *couette;
  const auto it = routes.find(route);
  if (it == routes.end()) throw NotFoundError("no route GET /api/v1/" + route);
  bool csv = false;
  const Answer answer = it->second(store, params, csv);
  if (csv) return {"text/csv", csv_text(answer)};
  return {"application/json", answer.body.dump()};
}

}  // namespace shearflow
