#include "analysis/nonlinearity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

namespace {

// Central bins [first, last) that are averaged, given the bin count.
void central_bins(std::size_t bins, std::size_t excluded, std::size_t& first, std::size_t& last) {
  if (bins <= 2 * excluded) {
    throw std::invalid_argument("degree of nonlinearity: excluding " + std::to_string(excluded) +
                                " bins at each wall leaves none of " + std::to_string(bins));
  }
  first = excluded;
  last = bins - excluded;
}

// Mean of term(b) over the central bins whose reference is usable (|reference| above
// 1e-12 of the largest); `what` names the caller in the error for a zero reference.
template <typename Term>
double mean_over_central_bins(const std::vector<double>& reference, std::size_t excluded,
                              const char* what, Term term) {
  std::size_t first = 0, last = 0;
  central_bins(reference.size(), excluded, first, last);
  double largest = 0.0;
  for (std::size_t b = first; b < last; ++b) largest = std::max(largest, std::abs(reference[b]));
  const double smallest_usable = 1e-12 * largest;
  double sum = 0.0;
  std::size_t used = 0;
  for (std::size_t b = first; b < last; ++b) {
    if (!(std::abs(reference[b]) > smallest_usable)) continue;
    sum += term(b);
    ++used;
  }
  if (used == 0) throw std::invalid_argument(std::string(what) + ": reference profile is zero");
  return sum / static_cast<double>(used);
}

}  // namespace

double mean_nonlinearity(const std::vector<double>& v_x, const std::vector<double>& reference,
                         std::size_t excluded_bins) {
  if (v_x.size() != reference.size()) {
    throw std::invalid_argument("mean_nonlinearity: profile has " + std::to_string(v_x.size()) +
                                " bins, reference " + std::to_string(reference.size()));
  }
  return mean_over_central_bins(reference, excluded_bins, "mean_nonlinearity", [&](std::size_t b) {
    return std::abs(1.0 - v_x[b] / reference[b]);
  });
}

double mean_signed_nonlinearity(const std::vector<double>& v_x,
                                const std::vector<double>& reference, std::size_t excluded_bins) {
  if (v_x.size() != reference.size()) {
    throw std::invalid_argument("mean_signed_nonlinearity: profile has " +
                                std::to_string(v_x.size()) + " bins, reference " +
                                std::to_string(reference.size()));
  }
  return mean_over_central_bins(reference, excluded_bins, "mean_signed_nonlinearity",
                                [&](std::size_t b) { return 1.0 - v_x[b] / reference[b]; });
}

double nonlinearity_noise_floor(const std::vector<double>& reference,
                                const std::vector<double>& error, std::size_t excluded_bins) {
  if (reference.size() != error.size()) {
    throw std::invalid_argument("nonlinearity_noise_floor: reference has " +
                                std::to_string(reference.size()) + " bins, errors " +
                                std::to_string(error.size()));
  }
  const double folded = std::sqrt(2.0 / std::acos(-1.0));  // mean |x| / sigma of a normal
  return mean_over_central_bins(
      reference, excluded_bins, "nonlinearity_noise_floor",
      [&](std::size_t b) { return folded * error[b] / std::abs(reference[b]); });
}

NonlinearityCurve degree_of_nonlinearity(const std::vector<double>& time,
                                         const std::vector<std::vector<double>>& mean_v_x,
                                         const NonlinearityOptions& options) {
  if (time.empty()) throw std::invalid_argument("degree_of_nonlinearity: no samples");
  if (time.size() != mean_v_x.size()) {
    throw std::invalid_argument("degree_of_nonlinearity: " + std::to_string(time.size()) +
                                " times but " + std::to_string(mean_v_x.size()) + " profiles");
  }
  const std::size_t bins = mean_v_x.front().size();
  for (std::size_t i = 0; i < mean_v_x.size(); ++i) {
    if (mean_v_x[i].size() != bins) {
      throw std::invalid_argument("degree_of_nonlinearity: profile " + std::to_string(i) + " has " +
                                  std::to_string(mean_v_x[i].size()) + " bins, expected " +
                                  std::to_string(bins));
    }
  }
  NonlinearityCurve curve;
  curve.reference_window =
      options.reference_window.value_or(late_window(time, options.reference_fraction));
  central_bins(bins, options.excluded_bins, curve.first_bin, curve.last_bin);

  curve.reference_v_x.assign(bins, 0.0);
  std::size_t in_window = 0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (!curve.reference_window.contains(time[i])) continue;
    for (std::size_t b = 0; b < bins; ++b) curve.reference_v_x[b] += mean_v_x[i][b];
    ++in_window;
  }
  if (in_window == 0) {
    throw std::invalid_argument("degree_of_nonlinearity: no sample in the reference window [" +
                                std::to_string(curve.reference_window.t_start) + ", " +
                                std::to_string(curve.reference_window.t_end) + "]");
  }
  for (double& v : curve.reference_v_x) v /= static_cast<double>(in_window);
  if (options.reference_profile) {
    if (options.reference_profile->size() != bins) {
      throw std::invalid_argument("degree_of_nonlinearity: reference profile has " +
                                  std::to_string(options.reference_profile->size()) +
                                  " bins, profiles " + std::to_string(bins));
    }
    curve.reference_v_x = *options.reference_profile;
  }

  curve.reference_drift = std::numeric_limits<double>::quiet_NaN();
  if (in_window >= 2) {
    std::vector<double> first_half(bins, 0.0), second_half(bins, 0.0);
    std::size_t seen = 0, n_first = 0, n_second = 0;
    for (std::size_t i = 0; i < time.size(); ++i) {
      if (!curve.reference_window.contains(time[i])) continue;
      const bool first = 2 * seen < in_window;
      auto& half = first ? first_half : second_half;
      for (std::size_t b = 0; b < bins; ++b) half[b] += mean_v_x[i][b];
      ++(first ? n_first : n_second);
      ++seen;
    }
    for (std::size_t b = 0; b < bins; ++b) {
      first_half[b] /= static_cast<double>(n_first);
      second_half[b] /= static_cast<double>(n_second);
    }
    curve.reference_drift = mean_nonlinearity(second_half, first_half, options.excluded_bins);
  }

  curve.time = time;
  const auto measure = [&](const std::vector<std::vector<double>>& profiles,
                           std::vector<double>& delta, std::vector<double>& signed_delta) {
    delta.reserve(profiles.size());
    signed_delta.reserve(profiles.size());
    for (const auto& profile : profiles) {
      delta.push_back(mean_nonlinearity(profile, curve.reference_v_x, options.excluded_bins));
      signed_delta.push_back(
          mean_signed_nonlinearity(profile, curve.reference_v_x, options.excluded_bins));
    }
  };
  measure(mean_v_x, curve.delta, curve.signed_delta);
  if (options.smoothing > 0.0) {
    measure(smooth_in_log_time(time, mean_v_x, options.smoothing), curve.smoothed_delta,
            curve.smoothed_signed_delta);
  } else {
    curve.smoothed_delta = curve.delta;
    curve.smoothed_signed_delta = curve.signed_delta;
  }
  return curve;
}

NonlinearityCurve degree_of_nonlinearity(const std::vector<EnsembleSample>& ensemble,
                                         const NonlinearityOptions& options) {
  std::vector<std::vector<double>> profiles;
  profiles.reserve(ensemble.size());
  for (const auto& e : ensemble) profiles.push_back(e.v_x.mean);
  NonlinearityCurve curve = degree_of_nonlinearity(times_of(ensemble), profiles, options);
  for (const auto& e : ensemble) curve.seeds.push_back(e.seeds);
  return curve;
}

std::optional<double> linearization_time(const std::vector<double>& time,
                                         const std::vector<double>& delta, double threshold) {
  if (time.size() != delta.size()) {
    throw std::invalid_argument("linearization_time: " + std::to_string(time.size()) +
                                " times but " + std::to_string(delta.size()) + " values");
  }
  if (time.empty() || !(delta.back() < threshold)) return std::nullopt;
  std::size_t k = delta.size() - 1;  // first index of the final run below threshold
  while (k > 0 && delta[k - 1] < threshold) --k;
  if (k == 0) return time.front();
  const double t0 = time[k - 1], t1 = time[k];
  const double d0 = delta[k - 1], d1 = delta[k];
  if (!(d0 > d1)) return t1;  // NaN or no decrease: take the first sample below
  return t0 + (t1 - t0) * (d0 - threshold) / (d0 - d1);
}

std::optional<double> linearization_time(const NonlinearityCurve& curve, double threshold) {
  return linearization_time(
      curve.time, curve.smoothed_delta.empty() ? curve.delta : curve.smoothed_delta, threshold);
}

const char* unresolved_name(Unresolved reason) {
  switch (reason) {
    case Unresolved::NoiseFloor:
      return "noise_floor";
    case Unresolved::ReferenceDrift:
      return "reference_drift";
    case Unresolved::ReferenceWindow:
      return "reference_window";
    case Unresolved::SeedSpread:
      return "seed_spread";
  }
  return "unknown";
}

std::vector<Unresolved> linearization_checks(std::optional<double> t_l, double noise_floor,
                                             double reference_drift,
                                             const std::optional<TimeWindow>& reference_window,
                                             double threshold, double t_l_error) {
  const auto too_large = [&](double x) { return !std::isnan(x) && !(x < 0.5 * threshold); };
  std::vector<Unresolved> reasons;
  if (too_large(noise_floor)) reasons.push_back(Unresolved::NoiseFloor);
  if (too_large(reference_drift)) reasons.push_back(Unresolved::ReferenceDrift);
  if (t_l && reference_window && !(kReferenceSeparation * *t_l <= reference_window->t_start)) {
    reasons.push_back(Unresolved::ReferenceWindow);
  }
  if (t_l && t_l_error >= *t_l) reasons.push_back(Unresolved::SeedSpread);  // false for NaN
  return reasons;
}

std::optional<double> last_sample_for_reference(double t_l, double t_first, double spacing,
                                                double reference_fraction) {
  if (!(spacing > 0.0)) {
    throw std::invalid_argument("last_sample_for_reference: spacing must be positive, got " +
                                std::to_string(spacing));
  }
  if (!(reference_fraction > 0.0 && reference_fraction < 1.0)) return std::nullopt;
  // The window of n samples starts at sample n - ceil(fraction n), which grows by 0 or 1
  // with n: the first n whose start index reaches `wanted` is the answer.
  const double wanted =
      std::max(0.0, std::ceil((kReferenceSeparation * t_l - t_first) / spacing - 1e-9));
  auto n = static_cast<std::size_t>(wanted) + 1;
  const auto start = [&](std::size_t samples) {
    const auto keep =
        static_cast<std::size_t>(std::ceil(reference_fraction * static_cast<double>(samples)));
    return static_cast<double>(samples - std::max<std::size_t>(keep, 1));
  };
  while (start(n) < wanted) ++n;
  return t_first + spacing * static_cast<double>(n - 1);
}

std::vector<std::vector<double>> smooth_in_log_time(
    const std::vector<double>& time, const std::vector<std::vector<double>>& profiles,
    double relative_width) {
  if (time.size() != profiles.size()) {
    throw std::invalid_argument("smooth_in_log_time: " + std::to_string(time.size()) +
                                " times but " + std::to_string(profiles.size()) + " values");
  }
  if (!(relative_width > 0.0) || profiles.empty()) return profiles;
  const std::size_t bins = profiles.front().size();
  for (const auto& profile : profiles) {
    if (profile.size() != bins) {
      throw std::invalid_argument("smooth_in_log_time: profiles of " + std::to_string(bins) +
                                  " and " + std::to_string(profile.size()) + " bins");
    }
  }
  std::vector<std::vector<double>> smoothed(profiles.size());
  std::vector<double> sum(bins, 0.0);
  std::size_t low = 0, high = 0;  // the window [low, high) of the current sample
  for (std::size_t k = 0; k < profiles.size(); ++k) {
    const double half = 0.5 * relative_width * std::abs(time[k]);
    for (; high < profiles.size() && time[high] <= time[k] + half; ++high) {
      for (std::size_t b = 0; b < bins; ++b) sum[b] += profiles[high][b];
    }
    for (; low < k && time[low] < time[k] - half; ++low) {
      for (std::size_t b = 0; b < bins; ++b) sum[b] -= profiles[low][b];
    }
    smoothed[k] = sum;
    for (double& v : smoothed[k]) v /= static_cast<double>(high - low);
  }
  return smoothed;
}

std::vector<double> smooth_in_log_time(const std::vector<double>& time,
                                       const std::vector<double>& values, double relative_width) {
  std::vector<std::vector<double>> profiles;
  profiles.reserve(values.size());
  for (double v : values) profiles.push_back({v});
  std::vector<double> smoothed;
  smoothed.reserve(values.size());
  for (const auto& one : smooth_in_log_time(time, profiles, relative_width))
    smoothed.push_back(one[0]);
  return smoothed;
}

}  // namespace shearflow::analysis
