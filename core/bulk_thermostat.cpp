#include "bulk_thermostat.hpp"

#include <algorithm>
#include <cmath>

namespace shearflow {

BulkThermostat::BulkThermostat(const ExperimentSpec& spec, std::size_t bulk_count)
    : bulk_count_(bulk_count),
      bins_(spec.bin_count()),
      bin_height_(spec.L_y / spec.bin_count()),
      noise_amplitude_(std::sqrt(2.0 * kBulkThermostatRate * spec.bulk_temperature / spec.dt)),
      bin_of_(bulk_count),
      noise_x_(bulk_count),
      noise_y_(bulk_count),
      count_(bins_),
      sum_vx_(bins_),
      sum_vy_(bins_),
      sum_noise_x_(bins_),
      sum_noise_y_(bins_) {}

void BulkThermostat::apply(ParticleSystem& system, Rng& rng) {
  for (auto* sums : {&count_, &sum_vx_, &sum_vy_, &sum_noise_x_, &sum_noise_y_}) {
    std::fill(sums->begin(), sums->end(), 0.0);
  }
  // Uniform noise of unit variance: sqrt(12) (U - 1/2).
  const double scale = noise_amplitude_ * std::sqrt(12.0);
  for (std::size_t i = 0; i < bulk_count_; ++i) {
    // The bins of SampleAccumulator::add.
    const int bin =
        std::clamp(static_cast<int>(std::floor(system.y[i] / bin_height_)), 0, bins_ - 1);
    bin_of_[i] = bin;
    noise_x_[i] = scale * (rng.uniform() - 0.5);
    noise_y_[i] = scale * (rng.uniform() - 0.5);
    count_[bin] += 1.0;
    sum_vx_[bin] += system.vx[i];
    sum_vy_[bin] += system.vy[i];
    sum_noise_x_[bin] += noise_x_[i];
    sum_noise_y_[bin] += noise_y_[i];
  }
  for (std::size_t i = 0; i < bulk_count_; ++i) {
    const int bin = bin_of_[i];
    const double n = count_[bin];
    system.fx[i] += -kBulkThermostatRate * (system.vx[i] - sum_vx_[bin] / n) +
                    (noise_x_[i] - sum_noise_x_[bin] / n);
    system.fy[i] += -kBulkThermostatRate * (system.vy[i] - sum_vy_[bin] / n) +
                    (noise_y_[i] - sum_noise_y_[bin] / n);
  }
}

}  // namespace shearflow
