// SampleAccumulator::add against the plain per-particle definition of its sums: every
// sum the same to the bit, on random configurations that reach every case of the
// packing-fraction cut (disks inside one bin, across one edge, across several when the
// bins are lower than a disk, partly or wholly outside the cell) and of the phase sums.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "observables.hpp"

namespace shearflow {
namespace {

// The sums of one observation, one particle at a time, in particle order: the
// definition that add's runs, windows and batches must reproduce exactly.
void reference_add(SampleSums& sums, const ExperimentSpec& spec, std::size_t bulk,
                   const ParticleSystem& system, double time) {
  const int bins = spec.bin_count();
  const int phase_bins = vibration_phase_bins(spec);
  const double height = spec.L_y / bins;
  const VibrationPhase phase = vibration_phase(spec.omega, time, phase_bins);
  ++sums.observations;
  double mean_vx = 0.0, mean_vy = 0.0, sum_vxvy = 0.0, kinetic = 0.0;
  for (std::size_t i = 0; i < bulk; ++i) {
    const double vx = system.vx[i], vy = system.vy[i];
    const int bin = std::clamp(static_cast<int>(std::floor(system.y[i] / height)), 0, bins - 1);
    sums.count[bin] += 1.0;
    sums.sum_vx[bin] += vx;
    sums.sum_vy[bin] += vy;
    sums.sum_vy2[bin] += vy * vy;
    if (phase_bins > 1) {
      const std::size_t slot = static_cast<std::size_t>(bin) * phase_bins + phase.bin;
      sums.phase_count[slot] += 1.0;
      sums.phase_sum_theta[slot] += phase.offset;
      sums.phase_sum_theta2[slot] += phase.offset * phase.offset;
      sums.phase_sum_vy[slot] += vy;
      sums.phase_sum_vy2[slot] += vy * vy;
      sums.phase_sum_theta_vy[slot] += phase.offset * vy;
    }
    mean_vx += vx;
    mean_vy += vy;
    sum_vxvy += vx * vy;
    kinetic += 0.5 * (vx * vx + vy * vy);
  }
  if (phase_bins == 1) {
    sums.phase_count = sums.count;
    sums.phase_sum_vy = sums.sum_vy;
    sums.phase_sum_vy2 = sums.sum_vy2;
  }
  for (std::size_t i = 0; i < system.size(); ++i) {
    const double radius = 0.5 * system.diameter[i];
    const int low = static_cast<int>(std::floor((system.y[i] - radius) / height));
    const int high = static_cast<int>(std::floor((system.y[i] + radius) / height));
    if (high < 0 || low >= bins) continue;
    if (low == high) {
      sums.area[low] += M_PI * radius * radius;
      continue;
    }
    const int first_bin = std::max(low, 0);
    double below = disk_area_below(system.y[i], radius, first_bin * height);
    for (int bin = first_bin; bin <= std::min(high, bins - 1); ++bin) {
      const double above = disk_area_below(system.y[i], radius, (bin + 1) * height);
      sums.area[bin] += above - below;
      below = above;
    }
  }
  const double n = static_cast<double>(bulk);
  mean_vx /= n;
  mean_vy /= n;
  sums.stress_kinetic += -(sum_vxvy - n * mean_vx * mean_vy) / (spec.L_x() * spec.L_y);
  sums.kinetic_energy += kinetic / n;
}

// A cell of `bulk` disks ordered by rows (as prepared packings are) with a tenth out of
// order, then walls below 0 and above L_y; diameters 1 and 1.4.
ParticleSystem random_cell(const ExperimentSpec& spec, std::size_t bulk, std::size_t walls,
                           std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 0.3);
  ParticleSystem system;
  system.resize(bulk + 2 * walls);
  system.box_x = spec.L_x();
  system.periodic_y = false;
  for (std::size_t i = 0; i < bulk; ++i) {
    const double row = spec.L_y * (static_cast<double>(i) + unit(rng)) / bulk;
    system.y[i] = unit(rng) < 0.1 ? spec.L_y * unit(rng) : row;
    system.x[i] = system.box_x * unit(rng);
    system.role[i] = ParticleRole::Bulk;
  }
  for (std::size_t k = 0; k < 2 * walls; ++k) {
    const std::size_t i = bulk + k;
    system.y[i] = k < walls ? -1.5 * unit(rng) : spec.L_y + 1.5 * unit(rng);
    system.x[i] = system.box_x * unit(rng);
    system.role[i] = k < walls ? ParticleRole::BottomWall : ParticleRole::TopWall;
  }
  for (std::size_t i = 0; i < system.size(); ++i) {
    system.diameter[i] = unit(rng) < 0.5 ? 1.0 : 1.4;
    system.vx[i] = gauss(rng);
    system.vy[i] = gauss(rng);
  }
  return system;
}

void expect_same_bits(const std::vector<double>& actual, const std::vector<double>& expected,
                      const char* name) {
  ASSERT_EQ(actual.size(), expected.size()) << name;
  for (std::size_t k = 0; k < actual.size(); ++k) {
    EXPECT_EQ(actual[k], expected[k]) << name << "[" << k << "]";
  }
}

void check_against_reference(const ExperimentSpec& spec, unsigned seed) {
  std::mt19937_64 rng(seed);
  const std::size_t bulk = 300, walls = 20;
  const SampleAccumulator accumulator(spec, bulk);
  SampleSums fast, slow;
  fast.reset(accumulator.bins(), accumulator.phase_bins());
  slow.reset(accumulator.bins(), accumulator.phase_bins());
  for (int observation = 1; observation <= 5; ++observation) {
    const ParticleSystem system = random_cell(spec, bulk, walls, rng);
    const double time = 0.7 * observation;
    accumulator.add(fast, system, PairObservables{}, 0.0, 0.0, time);
    reference_add(slow, spec, bulk, system, time);
  }
  EXPECT_EQ(fast.observations, slow.observations);
  expect_same_bits(fast.count, slow.count, "count");
  expect_same_bits(fast.sum_vx, slow.sum_vx, "sum_vx");
  expect_same_bits(fast.sum_vy, slow.sum_vy, "sum_vy");
  expect_same_bits(fast.sum_vy2, slow.sum_vy2, "sum_vy2");
  expect_same_bits(fast.area, slow.area, "area");
  expect_same_bits(fast.phase_count, slow.phase_count, "phase_count");
  expect_same_bits(fast.phase_sum_theta, slow.phase_sum_theta, "phase_sum_theta");
  expect_same_bits(fast.phase_sum_theta2, slow.phase_sum_theta2, "phase_sum_theta2");
  expect_same_bits(fast.phase_sum_vy, slow.phase_sum_vy, "phase_sum_vy");
  expect_same_bits(fast.phase_sum_vy2, slow.phase_sum_vy2, "phase_sum_vy2");
  expect_same_bits(fast.phase_sum_theta_vy, slow.phase_sum_theta_vy, "phase_sum_theta_vy");
  EXPECT_EQ(fast.stress_kinetic, slow.stress_kinetic);
  EXPECT_EQ(fast.kinetic_energy, slow.kinetic_energy);
}

ExperimentSpec cell(double bin_height, double omega) {
  ExperimentSpec spec;
  spec.L_y = 40.0;
  spec.aspect = 0.5;
  spec.bin_height = bin_height;
  spec.omega = omega;
  spec.vibrated_wall = omega > 0.0 ? VibratedWall::Top : VibratedWall::None;
  return spec;
}

TEST(ObservablesReference, TheSumsAreThoseOfOneParticleAtATimeToTheBit) {
  for (unsigned seed = 1; seed <= 4; ++seed) check_against_reference(cell(2.8, 0.0), seed);
}

TEST(ObservablesReference, BinsLowerThanADiskCutItAtEveryEdge) {
  for (unsigned seed = 1; seed <= 4; ++seed) check_against_reference(cell(0.6, 0.0), seed);
}

TEST(ObservablesReference, ThePhaseSumsOfAVibratedWallAreTheSameToTheBit) {
  for (unsigned seed = 1; seed <= 4; ++seed) check_against_reference(cell(2.8, 0.8), seed);
}

}  // namespace
}  // namespace shearflow
