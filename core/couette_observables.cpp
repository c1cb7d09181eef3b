#include "couette_observables.hpp"

#include <algorithm>
#include <cmath>

#include "observables.hpp"

namespace shearflow {

void CouetteSums::reset(int bins) {
  observations = 0;
  for (auto* array : {&count, &sum_vtheta, &sum_vtheta2, &sum_vr, &area}) array->assign(bins, 0.0);
  torque_inner = torque_outer = 0.0;
  kinetic_energy = potential_energy = contacts = 0.0;
}

CouetteAccumulator::CouetteAccumulator(const ExperimentSpec& spec, std::size_t bulk_count)
    : spec_(spec),
      bulk_count_(bulk_count),
      bins_(spec.bin_count()),
      bin_width_((spec.R_2 - spec.R_1) / spec.bin_count()) {}

int CouetteAccumulator::bin_of(double r) const {
  return std::clamp(static_cast<int>(std::floor((r - spec_.R_1) / bin_width_)), 0, bins_ - 1);
}

double couette_rotations(const ExperimentSpec& spec, double time) {
  return spec.Omega * time / (2.0 * M_PI);
}

void CouetteAccumulator::add(CouetteSums& sums, const ParticleSystem& system,
                             const CouettePairSums& pairs) const {
  ++sums.observations;
  double kinetic = 0.0;
  radius_of_.resize(bulk_count_);
  for (std::size_t i = 0; i < bulk_count_; ++i) {
    const double x = system.x[i], y = system.y[i], vx = system.vx[i], vy = system.vy[i];
    const double r = std::hypot(x, y);
    radius_of_[i] = r;
    const double v_theta = (x * vy - y * vx) / r;
    const double v_r = (x * vx + y * vy) / r;
    const int bin = bin_of(r);
    sums.count[bin] += 1.0;
    sums.sum_vtheta[bin] += v_theta;
    sums.sum_vtheta2[bin] += v_theta * v_theta;
    sums.sum_vr[bin] += v_r;
    kinetic += 0.5 * (vx * vx + vy * vy);
  }
  // Packing fraction: the area of every disk (rings included) between each bin's circles,
  // the circles taken as straight across a disk (disk_area_below in r; radius <= 0.7
  // against R_1 >= 2.8, the curvature's share of a disk's area is below 1e-2 of it).
  // Each circle between two bins is cut once, the area below it serving both.
  for (std::size_t i = 0; i < system.size(); ++i) {
    const double radius = 0.5 * system.diameter[i];
    const double r = i < bulk_count_ ? radius_of_[i] : std::hypot(system.x[i], system.y[i]);
    const int low = static_cast<int>(std::floor((r - radius - spec_.R_1) / bin_width_));
    const int high = static_cast<int>(std::floor((r + radius - spec_.R_1) / bin_width_));
    if (high < 0 || low >= bins_) continue;
    if (low == high) {
      sums.area[low] += M_PI * radius * radius;
      continue;
    }
    const int first = std::max(low, 0), last = std::min(high, bins_ - 1);
    double below = disk_area_below(r, radius, spec_.R_1 + first * bin_width_);
    for (int bin = first; bin <= last; ++bin) {
      const double above = disk_area_below(r, radius, spec_.R_1 + (bin + 1) * bin_width_);
      sums.area[bin] += above - below;
      below = above;
    }
  }
  const double n = static_cast<double>(bulk_count_);
  const bool friction = spec_.b_t > 0.0;
  sums.torque_inner += ring_torque(system, ParticleRole::InnerRing, friction);
  sums.torque_outer += ring_torque(system, ParticleRole::OuterRing, friction);
  sums.kinetic_energy += kinetic / n;
  sums.potential_energy += pairs.potential_energy / n;
  sums.contacts += static_cast<double>(pairs.bulk_contacts) / n;
}

Sample CouetteAccumulator::finish(CouetteSums& sums, const ParticleSystem& system,
                                  const std::vector<std::int32_t>& tracers, std::uint64_t index,
                                  std::uint64_t step, double time) const {
  Sample sample;
  sample.index = index;
  sample.step = step;
  sample.time = time;
  sample.bin_height = bin_width_;
  const double observations = static_cast<double>(std::max<std::uint64_t>(1, sums.observations));
  for (int bin = 0; bin < bins_; ++bin) {
    const double count = sums.count[bin];
    const double mean = count > 0 ? sums.sum_vtheta[bin] / count : 0.0;
    const double mean_square = count > 0 ? sums.sum_vtheta2[bin] / count : 0.0;
    sample.v_theta.push_back(mean);
    sample.dv_theta2.push_back(std::max(0.0, mean_square - mean * mean));
    sample.v_r.push_back(count > 0 ? sums.sum_vr[bin] / count : 0.0);
    const double r_low = spec_.R_1 + bin * bin_width_;
    const double r_high = r_low + bin_width_;
    const double bin_area = M_PI * (r_high * r_high - r_low * r_low);
    sample.phi.push_back(sums.area[bin] / (observations * bin_area));
  }
  sample.torque_inner = sums.torque_inner / observations;
  sample.torque_outer = sums.torque_outer / observations;
  sample.rotations = couette_rotations(spec_, time);
  sample.kinetic_energy = sums.kinetic_energy / observations;
  sample.potential_energy = sums.potential_energy / observations;
  sample.contact_number = sums.contacts / observations;
  for (std::int32_t i : tracers) {
    sample.tracers.push_back(system.x[i]);
    sample.tracers.push_back(system.y[i]);
  }
  sums.reset(bins_);
  return sample;
}

}  // namespace shearflow
