#include "analysis/linearization_table.hpp"

#include <algorithm>
#include <limits>
#include <set>
#include <stdexcept>

namespace shearflow::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The checks of an estimate and, for a reference window too near t_l, the run end that
// would resolve it (the end of the last sample last_sample_for_reference asks for).
void check(LinearizationEstimate& estimate, const NonlinearityResult& full,
           const LinearizationOptions& options, double sample_interval) {
  if (!full.curve) return;
  std::optional<TimeWindow> window;
  if (!options.linear_reference) window = full.curve->reference_window;  // else a fixed reference
  estimate.unresolved =
      linearization_checks(estimate.t_l, estimate.noise_floor, estimate.reference_drift, window,
                           options.threshold, estimate.t_l_error);
  if (std::find(estimate.unresolved.begin(), estimate.unresolved.end(),
                Unresolved::ReferenceWindow) == estimate.unresolved.end()) {
    return;
  }
  const auto last =
      last_sample_for_reference(*estimate.t_l, full.curve->time.front(), sample_interval,
                                options.nonlinearity.reference_fraction);
  if (last) estimate.t_end_needed = *last + 0.5 * sample_interval;
}

// The Eq. (6) fit over the usable rows with t_l > t_s; nullopt with fewer than 3.
std::optional<PowerLawFit> try_fit(const std::vector<double>& u,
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
    return fit_linearization_power_law(u_used, t_used, t_s);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

}  // namespace

NonlinearityResult nonlinearity_of(const ProfileSeries& series, const LinearizationOptions& options,
                                   double u) {
  NonlinearityResult result;
  if (series.time.empty()) return result;
  try {
    NonlinearityOptions nonlinearity = options.nonlinearity;
    if (options.linear_reference) {
      nonlinearity.reference_profile = linear_profile(u, series.mean.front().size());
    }
    result.curve = degree_of_nonlinearity(series.time, series.mean, nonlinearity);
    result.t_l = linearization_time(*result.curve, options.threshold);
  } catch (const std::invalid_argument&) {
    result = {};  // e.g. a zero reference profile (u = 0): Delta undefined
  }
  return result;
}

LinearizationEstimate linearization_estimate(const GroupedProfileSeries& v_x,
                                             const LinearizationOptions& options, double u,
                                             double sample_interval) {
  LinearizationEstimate estimate;
  estimate.seeds = v_x.seeds();
  estimate.t_l_error = estimate.noise_floor = estimate.reference_drift = kNaN;
  const ProfileSeries all = v_x.series();
  const NonlinearityResult full = nonlinearity_of(all, options, u);
  estimate.t_l = full.t_l;
  if (full.curve) estimate.reference_drift = full.curve->reference_drift;
  const std::set<std::size_t> groups = v_x.groups();
  if (groups.size() < 2) {  // nothing to leave out
    estimate.reached_fraction = kNaN;
    check(estimate, full, options, sample_interval);
    return estimate;
  }
  // The noise floor is read where t_l is decided: at t_l, or at the last sample.
  const double t_floor = full.curve ? estimate.t_l.value_or(all.time.back()) : kNaN;
  std::vector<std::vector<double>> windows;  // per replicate, the smoothed profile at t_floor
  std::vector<double> reached;
  for (std::size_t g : groups) {
    const ProfileSeries replicate = v_x.series(g);
    estimate.replicates[g] = nonlinearity_of(replicate, options, u).t_l;
    if (estimate.replicates[g]) reached.push_back(*estimate.replicates[g]);
    if (full.curve) {
      std::vector<double> window = window_mean(replicate, t_floor, options.nonlinearity.smoothing);
      if (window.size() == full.curve->reference_v_x.size()) windows.push_back(std::move(window));
    }
  }
  estimate.reached_fraction =
      static_cast<double>(reached.size()) / static_cast<double>(groups.size());
  estimate.t_l_error = jackknife_error(reached);
  if (windows.size() >= 2) {
    std::vector<double> error(windows.front().size());
    for (std::size_t b = 0; b < error.size(); ++b) {
      std::vector<double> values;
      for (const auto& window : windows) values.push_back(window[b]);
      error[b] = jackknife_error(values);
    }
    try {
      estimate.noise_floor = nonlinearity_noise_floor(full.curve->reference_v_x, error,
                                                      options.nonlinearity.excluded_bins);
    } catch (const std::invalid_argument&) {
      // too few bins: no floor
    }
  }
  check(estimate, full, options, sample_interval);
  return estimate;
}

std::optional<PowerLawFit> fit_with_jackknife(const std::vector<double>& u,
                                              const std::vector<LinearizationEstimate>& rows,
                                              double t_s) {
  std::vector<std::optional<double>> t_l;
  std::vector<bool> usable;
  std::set<std::size_t> groups;
  for (const auto& row : rows) {
    t_l.push_back(row.t_l);
    usable.push_back(row.resolved());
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
  fit->A_error = jackknife_error(A);
  fit->u_l_error = jackknife_error(u_l);
  fit->beta_error = jackknife_error(beta);
  std::vector<double> u_used, t_used, error_used;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!usable[i] || !rows[i].t_l) continue;
    u_used.push_back(u[i]);
    t_used.push_back(*rows[i].t_l);
    error_used.push_back(rows[i].t_l_error);
  }
  fit->u_l_upper = u_l_upper_limit(u_used, t_used, error_used, t_s);
  return fit;
}

SteadyShape steady_shape(const ProfileEstimate& v_x, double u, double threshold,
                         std::size_t excluded_bins) {
  SteadyShape shape;
  shape.nonlinearity = shape.noise_floor = kNaN;
  const std::size_t bins = v_x.mean.size();
  if (u == 0.0 || bins == 0) return shape;
  const std::vector<double> linear = linear_profile(u, bins);
  try {
    shape.nonlinearity = mean_nonlinearity(v_x.mean, linear, excluded_bins);
    shape.noise_floor = nonlinearity_noise_floor(linear, v_x.standard_error, excluded_bins);
  } catch (const std::invalid_argument&) {
    return shape;  // too few bins
  }
  if (shape.noise_floor < 0.5 * threshold) shape.nonlinear = shape.nonlinearity >= threshold;
  return shape;
}

}  // namespace shearflow::analysis
