#include "observables.hpp"

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
  add_velocity_sums(sums, system, phase);
  add_areas(sums, system);
  add_scalar_sums(sums, system, pairs, top_force, bottom_force);
}

void disk_bins(const ParticleSystem& system, std::size_t n, double height, int bins,
               std::vector<std::int32_t>& bin_of) {
  bin_of.resize(n);
  const double* __restrict y = system.y.data();
  std::int32_t* __restrict bin = bin_of.data();
  const double last = static_cast<double>(bins - 1);
  for (std::size_t i = 0; i < n; ++i) {
    bin[i] = static_cast<std::int32_t>(std::min(std::max(y[i] / height, 0.0), last));
  }
}

// The bin of every bulk particle first (disk_bins). Then the sums, in particle
// order: the particles are ordered by rows, so consecutive ones mostly share a bin (and
// so a phase slot, the phase being one per observation), and a run of them is summed
// in registers and written when the bin changes: the same additions, in the same
// order, as one add to memory per particle.
void SampleAccumulator::add_velocity_sums(SampleSums& sums, const ParticleSystem& system,
                                          const VibrationPhase& phase) const {
  const std::size_t n = bulk_count_;
  disk_bins(system, n, bin_height_, bins_, bin_of_);
  const double theta = phase.offset;
  // With one phase bin (theta = 0) the phase sums are the per-bin sums themselves and
  // the theta sums stay 0.
  const bool phased = phase_bins_ > 1;
  const double* vx = system.vx.data();
  const double* vy = system.vy.data();
  int run_bin = -1;
  std::size_t slot = 0;
  double count = 0.0, sum_vx = 0.0, sum_vy = 0.0, sum_vy2 = 0.0;
  double p_count = 0.0, p_theta = 0.0, p_theta2 = 0.0, p_vy = 0.0, p_vy2 = 0.0, p_theta_vy = 0.0;
  auto end_run = [&] {
    if (run_bin < 0) return;
    sums.count[run_bin] = count;
    sums.sum_vx[run_bin] = sum_vx;
    sums.sum_vy[run_bin] = sum_vy;
    sums.sum_vy2[run_bin] = sum_vy2;
    if (!phased) return;
    sums.phase_count[slot] = p_count;
    sums.phase_sum_theta[slot] = p_theta;
    sums.phase_sum_theta2[slot] = p_theta2;
    sums.phase_sum_vy[slot] = p_vy;
    sums.phase_sum_vy2[slot] = p_vy2;
    sums.phase_sum_theta_vy[slot] = p_theta_vy;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const int bin = bin_of_[i];
    if (bin != run_bin) {
      end_run();
      run_bin = bin;
      count = sums.count[bin];
      sum_vx = sums.sum_vx[bin];
      sum_vy = sums.sum_vy[bin];
      sum_vy2 = sums.sum_vy2[bin];
      if (phased) {
        slot = static_cast<std::size_t>(bin) * phase_bins_ + phase.bin;
        p_count = sums.phase_count[slot];
        p_theta = sums.phase_sum_theta[slot];
        p_theta2 = sums.phase_sum_theta2[slot];
        p_vy = sums.phase_sum_vy[slot];
        p_vy2 = sums.phase_sum_vy2[slot];
        p_theta_vy = sums.phase_sum_theta_vy[slot];
      }
    }
    const double v = vy[i];
    count += 1.0;
    sum_vx += vx[i];
    sum_vy += v;
    sum_vy2 += v * v;
    if (phased) {
      p_count += 1.0;
      p_theta += theta;
      p_theta2 += theta * theta;
      p_vy += v;
      p_vy2 += v * v;
      p_theta_vy += theta * v;
    }
  }
  end_run();
  if (!phased) {
    sums.phase_count = sums.count;
    sums.phase_sum_vy = sums.sum_vy;
    sums.phase_sum_vy2 = sums.sum_vy2;
  }
}

// Packing fraction: the area of every disk (walls included) inside each bin. A disk
// wholly inside one bin adds pi r^2 to it; one that crosses a single bin edge inside the
// cell (every bulk disk when bins are at least a diameter high) adds the areas below and
// above that edge, each the difference of disk_area_below at the bin's two edges; any
// other disk (partly outside the cell, or across several edges) is cut at every edge.
// The bins of all disks come first, in a loop without branches; then the parts of the
// disks that cross one edge, where the asin is, in a loop of their own; then the sums,
// in particle order: the same values, added in the same order, as cutting each disk in
// turn.
void SampleAccumulator::add_areas(SampleSums& sums, const ParticleSystem& system) const {
  const std::size_t n = system.size();
  low_of_.resize(n);
  high_of_.resize(n);
  {
    const double* __restrict y = system.y.data();
    const double* __restrict diameter = system.diameter.data();
    std::int32_t* __restrict low = low_of_.data();
    std::int32_t* __restrict high = high_of_.data();
    const double height = bin_height_;
    std::size_t i = 0;
#if defined(__SSE2__)
    // Two disks at a time: int(v) by cvttpd2dq, and 1 taken off where it lies above v
    // (the comparison's all-ones lanes, read as -1).
    const __m128d half = _mm_set1_pd(0.5), h = _mm_set1_pd(height);
    auto floor_pair = [](__m128d v) {
      const __m128i truncated = _mm_cvttpd_epi32(v);
      const __m128d above = _mm_cmpgt_pd(_mm_cvtepi32_pd(truncated), v);
      return _mm_add_epi32(truncated,
                           _mm_shuffle_epi32(_mm_castpd_si128(above), _MM_SHUFFLE(3, 3, 2, 0)));
    };
    for (; i + 2 <= n; i += 2) {
      const __m128d yc = _mm_loadu_pd(y + i);
      const __m128d radius = _mm_mul_pd(half, _mm_loadu_pd(diameter + i));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(low + i),
                       floor_pair(_mm_div_pd(_mm_sub_pd(yc, radius), h)));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(high + i),
                       floor_pair(_mm_div_pd(_mm_add_pd(yc, radius), h)));
    }
#endif
    for (; i < n; ++i) {
      const double radius = 0.5 * diameter[i];
      // floor(v) as int(v) - (int(v) > v), exact for |v| < 2^31.
      const double v_low = (y[i] - radius) / height;
      const double v_high = (y[i] + radius) / height;
      const std::int32_t t_low = static_cast<std::int32_t>(v_low);
      const std::int32_t t_high = static_cast<std::int32_t>(v_high);
      low[i] = t_low - (static_cast<double>(t_low) > v_low);
      high[i] = t_high - (static_cast<double>(t_high) > v_high);
    }
  }
  // The disks across one edge inside the cell: their two parts.
  crossing_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t low = low_of_[i];
    if (low >= 0 && high_of_[i] == low + 1 && low + 1 < bins_) {
      crossing_.push_back(static_cast<std::int32_t>(i));
    }
  }
  parts_.resize(2 * crossing_.size());
  for (std::size_t k = 0; k < crossing_.size(); ++k) {
    const std::int32_t i = crossing_[k];
    const double radius = 0.5 * system.diameter[i];
    const double yc = system.y[i];
    const int low = low_of_[i];
    const double below = disk_area_below(yc, radius, low * bin_height_);
    const double middle = disk_area_below(yc, radius, (low + 1) * bin_height_);
    const double above = disk_area_below(yc, radius, (low + 2) * bin_height_);
    parts_[2 * k] = middle - below;
    parts_[2 * k + 1] = above - middle;
  }
  // The sums, in particle order. Consecutive disks mostly lie in the same two bins, so
  // those two sums are kept in registers (a window of bins `first`, first + 1) and
  // written when the disks move on: each bin's additions stay in particle order.
  double* area = sums.area.data();
  int first = -1;  // the window's lower bin; -1: none
  double sum_first = 0.0, sum_second = 0.0;
  auto close_window = [&] {
    if (first < 0) return;
    area[first] = sum_first;
    if (first + 1 < bins_) area[first + 1] = sum_second;
    first = -1;
  };
  auto open_window = [&](int bin) {
    if (first >= 0 && bin == first + 1) {  // slide up by one bin
      area[first] = sum_first;
      sum_first = sum_second;
    } else {
      close_window();
      sum_first = area[bin];
    }
    first = bin;
    sum_second = bin + 1 < bins_ ? area[bin + 1] : 0.0;
  };
  std::size_t next_crossing = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int low = low_of_[i];
    const int high = high_of_[i];
    if (next_crossing < crossing_.size() &&
        crossing_[next_crossing] == static_cast<std::int32_t>(i)) {
      if (low != first) open_window(low);
      sum_first += parts_[2 * next_crossing];
      sum_second += parts_[2 * next_crossing + 1];
      ++next_crossing;
      continue;
    }
    const double radius = 0.5 * system.diameter[i];
    if (high < 0 || low >= bins_) continue;  // wholly outside the cell
    if (low == high) {                       // wholly inside one bin
      const double disk = M_PI * radius * radius;
      if (low == first) {
        sum_first += disk;
      } else if (first >= 0 && low == first + 1) {
        sum_second += disk;
      } else {
        open_window(low);
        sum_first += disk;
      }
      continue;
    }
    // The area below each bin edge, once per edge.
    close_window();
    const int first_bin = std::max(low, 0);
    double below = disk_area_below(system.y[i], radius, first_bin * bin_height_);
    for (int bin = first_bin; bin <= std::min(high, bins_ - 1); ++bin) {
      const double above = disk_area_below(system.y[i], radius, (bin + 1) * bin_height_);
      area[bin] += above - below;
      below = above;
    }
  }
  close_window();
}

// Eq. (4)'s stress, each part with the paper's sign, sigma_xy = -(1/A)(sum dv_x dv_y +
// sum r_x F_y), the wall stresses, the energies and the contact number.
void SampleAccumulator::add_scalar_sums(SampleSums& sums, const ParticleSystem& system,
                                        const PairObservables& pairs, double top_force,
                                        double bottom_force) const {
  const std::size_t bulk = bulk_count_;
  double mean_vx = 0.0, mean_vy = 0.0, sum_vxvy = 0.0, kinetic = 0.0;
  for (std::size_t i = 0; i < bulk; ++i) {
    const double vx = system.vx[i], vy = system.vy[i];
    mean_vx += vx;
    mean_vy += vy;
    sum_vxvy += vx * vy;
    kinetic += 0.5 * (vx * vx + vy * vy);
  }
  const double n = static_cast<double>(bulk);
  mean_vx /= n;
  mean_vy /= n;
  const double area = spec_.L_x() * spec_.L_y;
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
