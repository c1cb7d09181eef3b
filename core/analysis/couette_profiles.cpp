#include "analysis/couette_profiles.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Per-bin mean and error over the seeds' time-averaged profiles.
ProfileEstimate over_seeds(const std::vector<std::vector<double>>& per_seed) {
  ProfileEstimate estimate;
  estimate.count = per_seed.size();
  if (per_seed.empty()) return estimate;
  const std::size_t bins = per_seed.front().size();
  std::vector<RunningMean> running(bins);
  for (const auto& profile : per_seed) {
    for (std::size_t b = 0; b < bins; ++b) running[b].add(profile[b]);
  }
  for (const auto& bin : running) {
    estimate.mean.push_back(bin.mean());
    estimate.standard_error.push_back(bin.standard_error());
  }
  return estimate;
}

// The mean of the finite values, with their error; count = how many were finite.
Estimate over_finite(const std::vector<double>& values) {
  RunningMean running;
  for (double v : values) {
    if (std::isfinite(v)) running.add(v);
  }
  if (running.count() == 0) return {kNaN, kNaN, 0};
  return running.estimate();
}

void check_length(const std::vector<double>& profile, std::size_t bins, const char* name) {
  if (profile.size() != bins) {
    throw std::invalid_argument(std::string("couette_window_profiles: a sample's '") + name +
                                "' has " + std::to_string(profile.size()) + " bins, expected " +
                                std::to_string(bins));
  }
}

}  // namespace

std::vector<RotationWindow> default_rotation_windows() {
  return {{20.0, 80.0}, {60.0, 80.0}};
}

double band_width(const std::vector<double>& distance, const std::vector<double>& ratio,
                  double fraction) {
  if (distance.size() != ratio.size()) {
    throw std::invalid_argument("band_width: " + std::to_string(distance.size()) +
                                " distances but " + std::to_string(ratio.size()) + " values");
  }
  for (std::size_t b = 0; b < ratio.size(); ++b) {
    if (ratio[b] >= fraction) continue;
    if (b == 0) return distance[0];
    const double drop = ratio[b - 1] - ratio[b];
    return distance[b - 1] + (distance[b] - distance[b - 1]) * (ratio[b - 1] - fraction) / drop;
  }
  return kNaN;
}

double decay_length(const std::vector<double>& distance, const std::vector<double>& ratio,
                    double fit_floor) {
  std::vector<double> x, log_ratio;
  for (std::size_t b = 0; b < ratio.size() && b < distance.size(); ++b) {
    if (!(ratio[b] >= fit_floor)) break;
    x.push_back(distance[b]);
    log_ratio.push_back(std::log(ratio[b]));
  }
  if (x.size() < 3) return kNaN;
  const LinearFit fit = fit_line(x, log_ratio);
  return fit.slope < 0.0 ? -1.0 / fit.slope : kNaN;
}

CouetteWindowProfiles couette_window_profiles(
    const std::vector<std::vector<CouetteProfileSample>>& seeds, const RotationWindow& window,
    const std::vector<double>& distance, double ring_speed, const BandOptions& options) {
  if (ring_speed == 0.0 || !std::isfinite(ring_speed)) {
    throw std::invalid_argument("couette_window_profiles: the ring speed Omega R_1 is " +
                                std::to_string(ring_speed) + ", must be nonzero");
  }
  if (!(window.to_rotation >= window.from_rotation)) {
    throw std::invalid_argument("couette_window_profiles: window to_rotation " +
                                std::to_string(window.to_rotation) + " < from_rotation " +
                                std::to_string(window.from_rotation));
  }
  if (!(options.fraction > 0.0 && options.fraction < 1.0) ||
      !(options.fit_floor > 0.0 && options.fit_floor < 1.0)) {
    throw std::invalid_argument("couette_window_profiles: band fraction " +
                                std::to_string(options.fraction) + " and fit floor " +
                                std::to_string(options.fit_floor) + " must be in (0, 1)");
  }
  const std::size_t bins = distance.size();
  std::vector<std::vector<double>> ratios, fluctuations, fractions;
  std::vector<double> widths, lengths;
  for (const auto& samples : seeds) {
    std::vector<double> v(bins, 0.0), dv2(bins, 0.0), phi(bins, 0.0);
    std::size_t count = 0;
    for (const auto& sample : samples) {
      if (!window.contains(sample.rotations)) continue;
      check_length(sample.v_theta, bins, "v_theta");
      check_length(sample.dv_theta2, bins, "dv_theta2");
      check_length(sample.phi, bins, "phi");
      for (std::size_t b = 0; b < bins; ++b) {
        v[b] += sample.v_theta[b];
        dv2[b] += sample.dv_theta2[b];
        phi[b] += sample.phi[b];
      }
      ++count;
    }
    if (count == 0) continue;
    const double n = static_cast<double>(count);
    for (std::size_t b = 0; b < bins; ++b) {
      v[b] /= n * ring_speed;
      dv2[b] /= n;
      phi[b] /= n;
    }
    widths.push_back(band_width(distance, v, options.fraction));
    lengths.push_back(decay_length(distance, v, options.fit_floor));
    ratios.push_back(std::move(v));
    fluctuations.push_back(std::move(dv2));
    fractions.push_back(std::move(phi));
  }
  CouetteWindowProfiles result;
  result.window = window;
  result.seeds = ratios.size();
  result.v_theta_over_ring = over_seeds(ratios);
  result.dv_theta2 = over_seeds(fluctuations);
  result.phi = over_seeds(fractions);
  result.band_width = over_finite(widths);
  result.decay_length = over_finite(lengths);
  return result;
}

}  // namespace shearflow::analysis
