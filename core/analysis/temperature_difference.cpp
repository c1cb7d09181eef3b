#include "analysis/temperature_difference.hpp"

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
  double bottom = 0.0, top = 0.0, variance = 0.0;
  for (std::size_t i = 0; i < per_side; ++i) {
    const std::size_t b = options.excluded_bins + i;
    const std::size_t t = bins - 1 - options.excluded_bins - i;
    bottom += dvy2.mean[b];
    top += dvy2.mean[t];
    if (with_errors) {
      variance += dvy2.standard_error[b] * dvy2.standard_error[b] +
                  dvy2.standard_error[t] * dvy2.standard_error[t];
    }
  }
  const double n = static_cast<double>(per_side);
  Estimate result;
  result.mean = (hot == Wall::Top ? top - bottom : bottom - top) / n;
  result.standard_error =
      with_errors ? std::sqrt(variance) / n : std::numeric_limits<double>::quiet_NaN();
  result.count = dvy2.count;
  return result;
}

double temperature_difference(const std::vector<double>& dvy2, Wall hot,
                              const TemperatureDifferenceOptions& options) {
  ProfileEstimate profile;
  profile.mean = dvy2;
  return temperature_difference(profile, hot, options).mean;
}

}  // namespace shearflow::analysis
