#include "bulk_thermostat.hpp"

#include <algorithm>
#include <cmath>

#include "observables.hpp"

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

// In four passes, each a loop of one kind, with the arithmetic of the plain per-disk
// definition: the bins (the samples' bins, disk_bins); the noise (the generator's numbers in the
// same order, x then y a disk); the bin sums, in disk order, each run of disks in one bin summed in
// registers (the disks are ordered by rows, so neighbours mostly share a bin; the same additions in
// the same order as one add to memory per disk); the forces, with each bin's means divided once.
void BulkThermostat::apply(ParticleSystem& system, Rng& rng) {
  const std::size_t n = bulk_count_;
  disk_bins(system, n, bin_height_, bins_, bin_of_);
  // Uniform noise of unit variance: sqrt(12) (U - 1/2).
  const double scale = noise_amplitude_ * std::sqrt(12.0);
  for (std::size_t i = 0; i < n; ++i) {
    noise_x_[i] = scale * (rng.uniform() - 0.5);
    noise_y_[i] = scale * (rng.uniform() - 0.5);
  }
  for (auto* sums : {&count_, &sum_vx_, &sum_vy_, &sum_noise_x_, &sum_noise_y_}) {
    std::fill(sums->begin(), sums->end(), 0.0);
  }
  const double* vx = system.vx.data();
  const double* vy = system.vy.data();
  for (std::size_t start = 0; start < n;) {
    const int bin = bin_of_[start];
    double count = count_[bin], svx = sum_vx_[bin], svy = sum_vy_[bin];
    double snx = sum_noise_x_[bin], sny = sum_noise_y_[bin];
    std::size_t i = start;
    for (; i < n && bin_of_[i] == bin; ++i) {
      count += 1.0;
      svx += vx[i];
      svy += vy[i];
      snx += noise_x_[i];
      sny += noise_y_[i];
    }
    count_[bin] = count;
    sum_vx_[bin] = svx;
    sum_vy_[bin] = svy;
    sum_noise_x_[bin] = snx;
    sum_noise_y_[bin] = sny;
    start = i;
  }
  // The bins' means, in the sums' place (a bin without disks is never read).
  for (int b = 0; b < bins_; ++b) {
    const double count = count_[b];
    if (count <= 0.0) continue;
    sum_vx_[b] /= count;
    sum_vy_[b] /= count;
    sum_noise_x_[b] /= count;
    sum_noise_y_[b] /= count;
  }
  double* fx = system.fx.data();
  double* fy = system.fy.data();
  for (std::size_t i = 0; i < n; ++i) {
    const int bin = bin_of_[i];
    fx[i] += -kBulkThermostatRate * (vx[i] - sum_vx_[bin]) + (noise_x_[i] - sum_noise_x_[bin]);
    fy[i] += -kBulkThermostatRate * (vy[i] - sum_vy_[bin]) + (noise_y_[i] - sum_noise_y_[bin]);
  }
}

}  // namespace shearflow
