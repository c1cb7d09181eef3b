#include "analysis/temperature_difference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

Wall hot_wall(VibratedWall vibrated) {
  return vibrated == VibratedWall::Bottom ? Wall::Bottom : Wall::Top;
}

Estimate temperature_difference(const ProfileEstimate& dvy2, Wall hot,
                                const TemperatureDifferenceOptions& options) {
  const std::size_t bins = dvy2.mean.size();
  const bool with_errors = !dvy2.standard_error.empty();
  if (with_errors && dvy2.standard_error.size() != bins) {
    throw std::invalid_argument("temperature_difference: " + std::to_string(bins) + " bins but " +
                                std::to_string(dvy2.standard_error.size()) + " standard errors");
  }
  const std::size_t per_side = options.bins_per_side;
  if (per_side == 0) throw std::invalid_argument("temperature_difference: bins_per_side is 0");
  if (2 * (options.excluded_bins + per_side) > bins) {
    throw std::invalid_argument("temperature_difference: " + std::to_string(bins) +
                                " bins are too few to exclude " +
                                std::to_string(options.excluded_bins) + " and average " +
                                std::to_string(per_side) + " at each wall");
  }
  // Group of one wall: its distance-from-wall range [first, end), as bin indices.
  const std::size_t end = options.excluded_bins + per_side;
  auto group = [&](Wall wall, std::size_t first, double& variance) {
    double sum = 0.0;
    variance = 0.0;
    for (std::size_t i = first; i < end; ++i) {
      const std::size_t b = wall == Wall::Bottom ? i : bins - 1 - i;
      sum += dvy2.mean[b];
      if (with_errors) variance += dvy2.standard_error[b] * dvy2.standard_error[b];
    }
    const double n = static_cast<double>(end - first);
    variance /= n * n;
    return sum / n;
  };
  const Wall cold = hot == Wall::Top ? Wall::Bottom : Wall::Top;
  double hot_variance = 0.0, cold_variance = 0.0;
  const double hot_mean =
      group(hot, options.include_hot_wall_bin ? 0 : options.excluded_bins, hot_variance);
  const double cold_mean = group(cold, options.excluded_bins, cold_variance);
  Estimate result;
  result.mean = hot_mean - cold_mean;
  result.standard_error = with_errors ? std::sqrt(hot_variance + cold_variance)
                                      : std::numeric_limits<double>::quiet_NaN();
  result.count = dvy2.count;
  return result;
}

double temperature_difference(const std::vector<double>& dvy2, Wall hot,
                              const TemperatureDifferenceOptions& options) {
  ProfileEstimate profile;
  profile.mean = dvy2;
  return temperature_difference(profile, hot, options).mean;
}

TemperatureThreshold temperature_threshold(const std::vector<ProfileShapePoint>& points) {
  TemperatureThreshold threshold;
  for (const auto& point : points) {
    if (!std::isfinite(point.delta_T)) continue;
    auto& side = point.nonlinear ? threshold.smallest_nonlinear : threshold.largest_linear;
    if (!side) {
      side = point.delta_T;
    } else {
      side = point.nonlinear ? std::min(*side, point.delta_T) : std::max(*side, point.delta_T);
    }
  }
  threshold.consistent = !threshold.largest_linear || !threshold.smallest_nonlinear ||
                         *threshold.largest_linear < *threshold.smallest_nonlinear;
  return threshold;
}

}  // namespace shearflow::analysis
