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

namespace {
const double kAsinMinusOne = std::asin(-1.0);
const double kAsinOne = std::asin(1.0);
}  // namespace

double disk_area_below(double yc, double radius, double h) {
  const double t = std::clamp((h - yc) / radius, -1.0, 1.0);
  // |t| = 1 (h clears the disk): asin(+-1) and sqrt(1 - t^2) = 0 are known, the sum is the same.
  const bool clear = t <= -1.0 || t >= 1.0;
  const double angle = t <= -1.0 ? kAsinMinusOne : t >= 1.0 ? kAsinOne : std::asin(t);
  const double chord = clear ? 0.0 : std::sqrt(1.0 - t * t);
  return radius * radius * (angle + t * chord + 0.5 * M_PI);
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
  // The particles are ordered by rows, so consecutive ones mostly share a bin: a run of
  // them is summed in registers, in particle order, and written when the bin changes
  // (the same additions as one add to memory per particle). With one phase bin (theta
  // = 0) the phase sums are the per-bin sums themselves and the theta sums stay 0.
  const bool phased = phase_bins_ > 1;
  int run_bin = -1;
  double run_count = 0.0, run_vx = 0.0, run_vy = 0.0, run_vy2 = 0.0;
  auto end_run = [&] {
    if (run_bin < 0) return;
    sums.count[run_bin] = run_count;
    sums.sum_vx[run_bin] = run_vx;
    sums.sum_vy[run_bin] = run_vy;
    sums.sum_vy2[run_bin] = run_vy2;
  };
  for (std::size_t i = 0; i < bulk_count_; ++i) {
    const double vx = system.vx[i], vy = system.vy[i];
    const int bin =
        std::clamp(static_cast<int>(std::floor(system.y[i] / bin_height_)), 0, bins_ - 1);
    if (bin != run_bin) {
      end_run();
      run_bin = bin;
      run_count = sums.count[bin];
      run_vx = sums.sum_vx[bin];
      run_vy = sums.sum_vy[bin];
      run_vy2 = sums.sum_vy2[bin];
    }
    run_count += 1.0;
    run_vx += vx;
    run_vy += vy;
    run_vy2 += vy * vy;
    if (phased) {
      const std::size_t slot = static_cast<std::size_t>(bin) * phase_bins_ + phase.bin;
      sums.phase_count[slot] += 1.0;
      sums.phase_sum_theta[slot] += theta;
      sums.phase_sum_theta2[slot] += theta * theta;
      sums.phase_sum_vy[slot] += vy;
      sums.phase_sum_vy2[slot] += vy * vy;
      sums.phase_sum_theta_vy[slot] += theta * vy;
    }
    mean_vx += vx;
    mean_vy += vy;
    sum_vxvy += vx * vy;
    kinetic += 0.5 * (vx * vx + vy * vy);
  }
  end_run();
  if (!phased) {
    sums.phase_count = sums.count;
    sums.phase_sum_vy = sums.sum_vy;
    sums.phase_sum_vy2 = sums.sum_vy2;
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
    // The area below each bin edge, once per edge.
    const int first_bin = std::max(low, 0);
    double below = disk_area_below(system.y[i], radius, first_bin * bin_height_);
    for (int bin = first_bin; bin <= std::min(high, bins_ - 1); ++bin) {
      const double above = disk_area_below(system.y[i], radius, (bin + 1) * bin_height_);
      sums.area[bin] += above - below;
      below = above;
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
