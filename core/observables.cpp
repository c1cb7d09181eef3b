#include "observables.hpp"

#include <algorithm>
#include <cmath>

namespace shearflow {

int vibration_phase_bins(const ExperimentSpec& spec) {
  return spec.vibrated_wall == VibratedWall::None ? 1 : kVibrationPhaseBins;
}

VibrationPhase vibration_phase(double omega, double time, int phase_bins) {
  if (phase_bins <= 1) return {};
  const double width = 2.0 * M_PI / phase_bins;
  double phase = std::fmod(omega * time, 2.0 * M_PI);
  if (phase < 0.0) phase += 2.0 * M_PI;
  const int bin = std::clamp(static_cast<int>(std::floor(phase / width)), 0, phase_bins - 1);
  return {bin, std::clamp(phase - bin * width, 0.0, width)};
}

void SampleSums::reset(int bins, int phase_bins) {
  observations = 0;
  for (auto* array : {&count, &sum_vx, &sum_vy, &sum_vy2, &area}) array->assign(bins, 0.0);
  for (auto* array : {&phase_count, &phase_sum_theta, &phase_sum_theta2, &phase_sum_vy,
                      &phase_sum_vy2, &phase_sum_theta_vy}) {
    array->assign(static_cast<std::size_t>(bins) * phase_bins, 0.0);
  }
  stress_kinetic = stress_conservative = stress_damping = 0.0;
  wall_top = wall_bottom = 0.0;
  kinetic_energy = potential_energy = contacts = 0.0;
}

double SampleSums::phase_resolved_variance(int bin, int phase_bins) const {
  const std::size_t first = static_cast<std::size_t>(bin) * phase_bins;
  double total = 0.0;
  for (int p = 0; p < phase_bins; ++p) total += phase_count[first + p];
  if (total <= 0.0) return 0.0;
  double variance = 0.0;
  for (int p = 0; p < phase_bins; ++p) {
    const std::size_t i = first + p;
    const double n = phase_count[i];
    if (n <= 0.0) continue;
    const double mean_vy = phase_sum_vy[i] / n;
    double within = phase_sum_vy2[i] / n - mean_vy * mean_vy;
    // Least-squares line in theta: take off the part of the variance it explains.
    const double mean_theta = phase_sum_theta[i] / n;
    const double theta_variance = phase_sum_theta2[i] / n - mean_theta * mean_theta;
    if (theta_variance > 1e-9 * (phase_sum_theta2[i] / n)) {
      const double covariance = phase_sum_theta_vy[i] / n - mean_theta * mean_vy;
      within -= covariance * covariance / theta_variance;
    }
    variance += (n / total) * within;
  }
  return std::max(0.0, variance);
}

double disk_area_below(double yc, double radius, double h) {
  const double t = std::clamp((h - yc) / radius, -1.0, 1.0);
  return radius * radius * (std::asin(t) + t * std::sqrt(1.0 - t * t) + 0.5 * M_PI);
}

std::vector<double> transverse_current(const ParticleSystem& system, int modes) {
  std::vector<double> current(2 * modes, 0.0);
  for (int n = 1; n <= modes; ++n) {
    const double k = 2.0 * M_PI * n / system.box_x;
    double re = 0.0, im = 0.0;
    for (std::size_t l = 0; l < system.size(); ++l) {
      re += system.vy[l] * std::cos(k * system.x[l]);
      im -= system.vy[l] * std::sin(k * system.x[l]);
    }
    current[2 * (n - 1)] = re;
    current[2 * (n - 1) + 1] = im;
  }
  return current;
}

SampleAccumulator::SampleAccumulator(const ExperimentSpec& spec, std::size_t bulk_count)
    : spec_(spec),
      bulk_count_(bulk_count),
      bins_(spec.bin_count()),
      phase_bins_(vibration_phase_bins(spec)),
      bin_height_(spec.L_y / spec.bin_count()) {}

void SampleAccumulator::add(SampleSums& sums, const ParticleSystem& system,
                            const PairObservables& pairs, double top_force, double bottom_force,
                            double time) const {
  ++sums.observations;
  const VibrationPhase phase = vibration_phase(spec_.omega, time, phase_bins_);
  const double theta = phase.offset;
  double mean_vx = 0.0, mean_vy = 0.0, sum_vxvy = 0.0, kinetic = 0.0;
  for (std::size_t i = 0; i < bulk_count_; ++i) {
    const double vx = system.vx[i], vy = system.vy[i];
    const int bin =
        std::clamp(static_cast<int>(std::floor(system.y[i] / bin_height_)), 0, bins_ - 1);
    sums.count[bin] += 1.0;
    sums.sum_vx[bin] += vx;
    sums.sum_vy[bin] += vy;
    sums.sum_vy2[bin] += vy * vy;
    const std::size_t slot = static_cast<std::size_t>(bin) * phase_bins_ + phase.bin;
    sums.phase_count[slot] += 1.0;
    sums.phase_sum_theta[slot] += theta;
    sums.phase_sum_theta2[slot] += theta * theta;
    sums.phase_sum_vy[slot] += vy;
    sums.phase_sum_vy2[slot] += vy * vy;
    sums.phase_sum_theta_vy[slot] += theta * vy;
    mean_vx += vx;
    mean_vy += vy;
    sum_vxvy += vx * vy;
    kinetic += 0.5 * (vx * vx + vy * vy);
  }
  // Packing fraction: the area of every disk (walls included) inside each bin.
  for (std::size_t i = 0; i < system.size(); ++i) {
    const double radius = 0.5 * system.diameter[i];
    const int low = static_cast<int>(std::floor((system.y[i] - radius) / bin_height_));
    const int high = static_cast<int>(std::floor((system.y[i] + radius) / bin_height_));
    if (high < 0 || low >= bins_) continue;  // wholly outside the cell
    if (low == high) {                       // wholly inside one bin
      sums.area[low] += M_PI * radius * radius;
      continue;
    }
    for (int bin = std::max(low, 0); bin <= std::min(high, bins_ - 1); ++bin) {
      sums.area[bin] += disk_area_below(system.y[i], radius, (bin + 1) * bin_height_) -
                        disk_area_below(system.y[i], radius, bin * bin_height_);
    }
  }
  const double n = static_cast<double>(bulk_count_);
  mean_vx /= n;
  mean_vy /= n;
  const double area = spec_.L_x() * spec_.L_y;
  // Eq. (4), each part with the paper's sign: sigma_xy = -(1/A)(sum dv_x dv_y + sum r_x F_y).
  sums.stress_kinetic += -(sum_vxvy - n * mean_vx * mean_vy) / area;
  sums.stress_conservative += -pairs.virial_xy_conservative / area;
  sums.stress_damping += -pairs.virial_xy_damping / area;
  sums.wall_top += top_force / spec_.L_x();
  sums.wall_bottom += bottom_force / spec_.L_x();
  sums.kinetic_energy += kinetic / n;
  sums.potential_energy += pairs.potential_energy / n;
  sums.contacts += static_cast<double>(pairs.bulk_contacts) / n;
}

Sample SampleAccumulator::finish(SampleSums& sums, std::uint64_t index, std::uint64_t step,
                                 double time, double top_displacement) const {
  Sample sample;
  sample.index = index;
  sample.step = step;
  sample.time = time;
  sample.bin_height = bin_height_;
  const double observations = static_cast<double>(std::max<std::uint64_t>(1, sums.observations));
  const double bin_area = bin_height_ * spec_.L_x();
  for (int bin = 0; bin < bins_; ++bin) {
    const double count = sums.count[bin];
    const double mean_vx = count > 0 ? sums.sum_vx[bin] / count : 0.0;
    const double mean_vy = count > 0 ? sums.sum_vy[bin] / count : 0.0;
    const double mean_vy2 = count > 0 ? sums.sum_vy2[bin] / count : 0.0;
    sample.v_x.push_back(mean_vx);
    sample.v_y.push_back(mean_vy);
    sample.dvy2.push_back(std::max(0.0, mean_vy2 - mean_vy * mean_vy));
    sample.dvy2_phase.push_back(sums.phase_resolved_variance(bin, phase_bins_));
    sample.phi.push_back(sums.area[bin] / (observations * bin_area));
  }
  sample.shear_stress_kinetic = sums.stress_kinetic / observations;
  sample.shear_stress_conservative = sums.stress_conservative / observations;
  sample.shear_stress_damping = sums.stress_damping / observations;
  sample.shear_stress =
      sample.shear_stress_kinetic + sample.shear_stress_conservative + sample.shear_stress_damping;
  sample.wall_stress_top = sums.wall_top / observations;
  sample.wall_stress_bottom = sums.wall_bottom / observations;
  sample.top_wall_displacement = top_displacement;
  sample.strain = top_displacement / spec_.L_y;
  sample.kinetic_energy = sums.kinetic_energy / observations;
  sample.potential_energy = sums.potential_energy / observations;
  sample.contact_number = sums.contacts / observations;
  sums.reset(bins_, phase_bins_);
  return sample;
}

}  // namespace shearflow
