// The profile-unbiased bulk thermostat (bulk_temperature): it holds the temperature of
// the velocities about the local mean flow and leaves the mean flow alone.
#include "bulk_thermostat.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "simulation.hpp"
#include "spec.hpp"

namespace shearflow {
namespace {

ExperimentSpec small_cell(double u, double b_n, double temperature, double t_end) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 7;
  spec.u = u;
  spec.b_n = b_n;
  spec.L_y = 16.0;
  spec.aspect = 0.6;
  spec.dt = 0.04;
  spec.t_end = t_end;
  spec.sample_interval = 10.0;
  spec.bulk_temperature = temperature;
  return spec;
}

std::vector<Sample> samples_of(const ExperimentSpec& spec) {
  Simulation simulation(spec);
  std::vector<Sample> samples;
  simulation.advance(UINT64_MAX, [&](const Sample& s) { samples.push_back(s); });
  return samples;
}

// Mean over samples from t_from on and over the bins of <dv_y^2>, and its standard error
// from the spread of the per-sample means (samples 10 apart, longer than the relaxation
// time 1 / (2 gamma) = 5 of the thermostat).
struct MeanAndError {
  double mean = 0.0, error = 0.0;
};
MeanAndError mean_temperature(const std::vector<Sample>& samples, double t_from) {
  std::vector<double> per_sample;
  for (const Sample& s : samples) {
    if (s.time <= t_from) continue;
    per_sample.push_back(std::accumulate(s.dvy2.begin(), s.dvy2.end(), 0.0) / s.dvy2.size());
  }
  MeanAndError result;
  const double n = static_cast<double>(per_sample.size());
  for (double value : per_sample) result.mean += value / n;
  double variance = 0.0;
  for (double value : per_sample) variance += (value - result.mean) * (value - result.mean);
  result.error = std::sqrt(variance / (n - 1) / n);
  return result;
}

TEST(BulkThermostat, ExertsNoForceOnAnyBinsMeanFlow) {
  const ExperimentSpec spec = small_cell(0.364, 0.0375, 2e-3, 10.0);
  Simulation simulation(spec);
  ParticleSystem system = simulation.system();
  const std::size_t bulk = system.count(ParticleRole::Bulk);
  for (std::size_t i = 0; i < bulk; ++i) {
    system.vx[i] = spec.u * system.y[i] / spec.L_y + 0.01 * std::sin(3.0 * i);
    system.vy[i] = 0.01 * std::cos(5.0 * i);
  }
  std::fill(system.fx.begin(), system.fx.end(), 0.0);
  std::fill(system.fy.begin(), system.fy.end(), 0.0);
  BulkThermostat thermostat(spec, bulk);
  Rng rng(1);
  thermostat.apply(system, rng);
  const int bins = spec.bin_count();
  std::vector<double> force_x(bins), force_y(bins), scale(bins);
  for (std::size_t i = 0; i < bulk; ++i) {
    const int bin =
        std::clamp(static_cast<int>(std::floor(system.y[i] / (spec.L_y / bins))), 0, bins - 1);
    force_x[bin] += system.fx[i];
    force_y[bin] += system.fy[i];
    scale[bin] += std::abs(system.fx[i]) + std::abs(system.fy[i]);
  }
  for (int bin = 0; bin < bins; ++bin) {
    ASSERT_GT(scale[bin], 0.0);
    // Zero up to rounding: 1e-12 of the sum of the magnitudes.
    EXPECT_NEAR(force_x[bin], 0.0, 1e-12 * scale[bin]) << "bin " << bin;
    EXPECT_NEAR(force_y[bin], 0.0, 1e-12 * scale[bin]) << "bin " << bin;
  }
  for (std::size_t i = bulk; i < system.size(); ++i) EXPECT_EQ(system.fx[i], 0.0);
}

// The definition, disk by disk, as the first engine computed it: the bins, the noise
// (x then y a disk), the bin sums in disk order, each force with its bin's means.
void reference_apply(const ExperimentSpec& spec, std::size_t bulk, ParticleSystem& system,
                     Rng& rng) {
  const int bins = spec.bin_count();
  const double height = spec.L_y / bins;
  const double scale =
      std::sqrt(2.0 * kBulkThermostatRate * spec.bulk_temperature / spec.dt) * std::sqrt(12.0);
  std::vector<int> bin_of(bulk);
  std::vector<double> nx(bulk), ny(bulk), count(bins), svx(bins), svy(bins), snx(bins), sny(bins);
  for (std::size_t i = 0; i < bulk; ++i) {
    const int bin = std::clamp(static_cast<int>(std::floor(system.y[i] / height)), 0, bins - 1);
    bin_of[i] = bin;
    nx[i] = scale * (rng.uniform() - 0.5);
    ny[i] = scale * (rng.uniform() - 0.5);
    count[bin] += 1.0;
    svx[bin] += system.vx[i];
    svy[bin] += system.vy[i];
    snx[bin] += nx[i];
    sny[bin] += ny[i];
  }
  for (std::size_t i = 0; i < bulk; ++i) {
    const int bin = bin_of[i];
    const double n = count[bin];
    system.fx[i] += -kBulkThermostatRate * (system.vx[i] - svx[bin] / n) + (nx[i] - snx[bin] / n);
    system.fy[i] += -kBulkThermostatRate * (system.vy[i] - svy[bin] / n) + (ny[i] - sny[bin] / n);
  }
}

TEST(BulkThermostat, TheForcesEqualThePlainPerDiskDefinitionToTheBit) {
  const ExperimentSpec spec = small_cell(0.364, 0.0375, 2e-3, 10.0);
  Simulation simulation(spec);
  ParticleSystem system = simulation.system();
  const std::size_t bulk = system.count(ParticleRole::Bulk);
  // Some disks out of row order and some outside the cell, so that runs of one bin are
  // short and the clamps are reached.
  std::swap(system.y[3], system.y[bulk - 4]);
  system.y[5] = -0.7;
  system.y[6] = spec.L_y + 0.9;
  for (std::size_t i = 0; i < bulk; ++i) {
    system.vx[i] = spec.u * system.y[i] / spec.L_y + 0.01 * std::sin(3.0 * i);
    system.vy[i] = 0.01 * std::cos(5.0 * i);
    system.fx[i] = 1e-3 * std::sin(7.0 * i);
    system.fy[i] = 1e-3 * std::cos(11.0 * i);
  }
  ParticleSystem expected = system;
  BulkThermostat thermostat(spec, bulk);
  Rng rng(42), reference_rng(42);
  for (int step = 0; step < 3; ++step) {  // the sums start from zero each step
    thermostat.apply(system, rng);
    reference_apply(spec, bulk, expected, reference_rng);
  }
  EXPECT_EQ(system.fx, expected.fx);
  EXPECT_EQ(system.fy, expected.fy);
  EXPECT_EQ(rng.state(), reference_rng.state());
}

TEST(BulkThermostat, UnshearedElasticBulkRelaxesToTheSetTemperature) {
  // Without damping (b_n = 0) nothing but the thermostat sets the temperature: <dv_y^2>
  // = T within 3 standard errors and 5 % (dvy2 divides by n, the bin mean removes one
  // degree of freedom of about 30: low by ~3 %).
  const double temperature = 2e-3;
  const MeanAndError measured =
      mean_temperature(samples_of(small_cell(0.0, 0.0, temperature, 600.0)), 100.0);
  EXPECT_NEAR(measured.mean, temperature, 3.0 * measured.error + 0.05 * temperature)
      << "error " << measured.error;
}

TEST(BulkThermostat, ShearedBulkKeepsItsMeanFlowAndItsTemperature) {
  const double u = 0.364, temperature = 2e-3;
  const std::vector<Sample> samples = samples_of(small_cell(u, 0.0375, temperature, 600.0));
  // The mean flow still spans the cell: the bin next to the top wall moves with more than
  // half the wall's speed, the one next to the bottom wall with less than half; a
  // thermostat about v = 0 would hold the middle of the cell near rest.
  std::vector<double> v_x(samples.front().v_x.size(), 0.0);
  int counted = 0;
  for (const Sample& s : samples) {
    if (s.time <= 200.0) continue;
    for (std::size_t b = 0; b < v_x.size(); ++b) v_x[b] += s.v_x[b];
    ++counted;
  }
  for (double& v : v_x) v /= counted;
  EXPECT_GT(v_x.back(), 0.5 * u);
  EXPECT_LT(v_x.front(), 0.5 * u);
  EXPECT_NEAR(v_x[v_x.size() / 2], 0.5 * u, 0.25 * u);
  // Shear heating against the thermostat and the damping b_n: the temperature stays
  // within a factor 2 of T.
  const MeanAndError measured = mean_temperature(samples, 200.0);
  EXPECT_GT(measured.mean, 0.5 * temperature);
  EXPECT_LT(measured.mean, 2.0 * temperature);
}

TEST(BulkThermostat, ResumeIsBitExact) {
  const ExperimentSpec spec = small_cell(0.364, 0.0375, 2e-3, 40.0);
  Simulation straight(spec);
  straight.advance(UINT64_MAX, nullptr);
  Simulation first(spec);
  first.advance(377, nullptr);
  Simulation second = Simulation::resume(spec, first.checkpoint());
  second.advance(UINT64_MAX, nullptr);
  EXPECT_EQ(second.checkpoint(), straight.checkpoint());
}

TEST(BulkThermostat, BadTemperatureIsRefusedNamingTheKey) {
  for (double bad : {-1e-3, std::nan(""), 2.0}) {
    ExperimentSpec spec = small_cell(0.364, 0.0375, bad, 10.0);
    try {
      spec.validate();
      FAIL() << "accepted bulk_temperature = " << bad;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("'bulk_temperature'"), std::string::npos)
          << error.what();
    }
  }
}

}  // namespace
}  // namespace shearflow
