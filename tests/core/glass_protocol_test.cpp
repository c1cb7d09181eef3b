#include "glass_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

#include "checkpoint.hpp"
#include "json/spec_json.hpp"
#include "simulation.hpp"

namespace shearflow {
namespace {

// A small glass run: box 12 x 17.6 (about 170 disks), two temperatures of 20 time
// units each, the first 10 of each not measured.
ExperimentSpec glass_run(double t_end) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 5;
  spec.L_y = 12.0;
  spec.aspect = 1.0;
  spec.dt = 0.04;
  spec.t_end = t_end;
  spec.sample_interval = 2.0;
  spec.protocol = Protocol::Glass;
  spec.temperatures = {0.02, 0.01};
  spec.temperature_interval = 20.0;
  spec.equilibration_time = 10.0;
  return spec;
}

std::vector<Sample> run_all(Simulation& simulation) {
  std::vector<Sample> samples;
  simulation.advance(UINT64_MAX, [&](const Sample& s) { samples.push_back(s); });
  return samples;
}

void expect_same_glass(const Sample& a, const Sample& b) {
  ASSERT_TRUE(a.glass && b.glass);
  EXPECT_EQ(a.glass->temperature, b.glass->temperature);
  EXPECT_EQ(a.glass->measured, b.glass->measured);
  EXPECT_EQ(a.glass->structure_factor, b.glass->structure_factor);
  EXPECT_EQ(a.glass->density_modes, b.glass->density_modes);
  EXPECT_EQ(a.glass->self_lags, b.glass->self_lags);
  EXPECT_EQ(a.glass->self_intermediate, b.glass->self_intermediate);
  EXPECT_EQ(a.glass->self_intermediate_plain, b.glass->self_intermediate_plain);
  EXPECT_EQ(a.kinetic_energy, b.kinetic_energy);
  EXPECT_EQ(a.potential_energy, b.potential_energy);
}

TEST(GlassProtocol, SamplesFollowTheTemperatureSchedule) {
  Simulation simulation(glass_run(60.0));
  const std::vector<Sample> samples = run_all(simulation);
  ASSERT_EQ(samples.size(), 30u);
  EXPECT_EQ(simulation.system().count(ParticleRole::Bulk), simulation.system().size());
  for (const Sample& s : samples) {
    ASSERT_TRUE(s.glass.has_value());
    const double start = s.time - 2.0;
    // 0-20: T = 0.02, 20-60: T = 0.01 (the last temperature holds past its interval).
    EXPECT_EQ(s.glass->temperature, start < 20.0 - 1e-9 ? 0.02 : 0.01) << s.time;
    const double offset = start < 20.0 - 1e-9 ? start : start - 20.0;
    EXPECT_EQ(s.glass->measured, offset >= 10.0 - 1e-9) << s.time;
    EXPECT_EQ(s.glass->structure_factor.size(),
              static_cast<std::size_t>(std::lround(kStructureMaxK / kStructureBinWidth)));
    EXPECT_GT(s.glass->k_0, kPeakWindowLow - 1e-9);
    EXPECT_LT(s.glass->k_0, kPeakWindowHigh + 1e-9);
    EXPECT_GT(s.glass->density_modes.size(), 0u);
    EXPECT_EQ(s.glass->density_modes.size() % 2, 0u);
    EXPECT_EQ(s.glass->self_lags.size(), s.glass->self_intermediate.size());
    // A mean of J_0, whose range is [-0.403, 1] (negative once disks have moved ~0.7 in
    // the liquid at T = 0.02).
    for (double f : s.glass->self_intermediate) {
      EXPECT_GE(f, -0.403);
      EXPECT_LE(f, 1.0);
    }
  }
  // Origins of the first temperature at t = 10, 12, 14, 16 (the window of 5 samples in
  // kSelfOrigins parts of one sample): the sample ending at t = 20 sees four of them.
  const Sample& last_of_first = samples[9];
  ASSERT_EQ(last_of_first.glass->self_lags.size(), 4u);
  EXPECT_NEAR(last_of_first.glass->self_lags[0], 10.0, 1e-9);
  EXPECT_NEAR(last_of_first.glass->self_lags[3], 4.0, 1e-9);
  // A new temperature drops them; its first origin begins at t = 30.
  EXPECT_TRUE(samples[10].glass->self_lags.empty());
  EXPECT_NEAR(samples[15].glass->self_lags.at(0), 2.0, 1e-9);
}

TEST(GlassProtocol, ThermostatHoldsTheKineticTemperature) {
  ExperimentSpec spec = glass_run(400.0);
  spec.temperatures = {0.01};
  spec.temperature_interval = 400.0;
  spec.equilibration_time = 0.0;
  Simulation simulation(spec);
  const std::vector<Sample> samples = run_all(simulation);
  // Kinetic energy per disk is T (unit mass, two degrees of freedom); after 5 / gamma
  // the mean of 150 samples of about 170 disks lies within 5 % of it.
  double sum = 0.0;
  int count = 0;
  for (const Sample& s : samples) {
    if (s.time <= 5.0 / kGlassLangevinFriction) continue;
    sum += s.kinetic_energy;
    ++count;
  }
  EXPECT_NEAR(sum / count, 0.01, 0.05 * 0.01);
}

TEST(GlassProtocol, ResumeIsBitExactAcrossATemperatureStep) {
  Simulation straight(glass_run(44.0));
  const std::vector<Sample> reference = run_all(straight);
  // Stop mid-interval while four origins are live (t = 18.52), then after the step.
  Simulation first(glass_run(44.0));
  std::vector<Sample> resumed;
  first.advance(463, [&](const Sample& s) { resumed.push_back(s); });
  Simulation second = Simulation::resume(glass_run(44.0), first.checkpoint());
  second.advance(300, [&](const Sample& s) { resumed.push_back(s); });
  Simulation third = Simulation::resume(glass_run(44.0), second.checkpoint());
  third.advance(UINT64_MAX, [&](const Sample& s) { resumed.push_back(s); });
  ASSERT_EQ(resumed.size(), reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) expect_same_glass(resumed[k], reference[k]);
  EXPECT_EQ(third.checkpoint(), straight.checkpoint());
}

TEST(GlassProtocol, CheckpointOfAnotherScheduleIsRefusedNamingTheKey) {
  Simulation simulation(glass_run(10.0));
  simulation.advance(10, nullptr);
  ExperimentSpec other = glass_run(10.0);
  other.equilibration_time = 4.0;
  try {
    Simulation::resume(other, simulation.checkpoint());
    FAIL() << "a checkpoint of another schedule was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("equilibration_time"), std::string::npos)
        << error.what();
  }
}

TEST(GlassProtocol, CheckpointRoundTripKeepsTheOrigins) {
  Simulation simulation(glass_run(44.0));
  simulation.advance(463, nullptr);
  const auto bytes = simulation.checkpoint();
  const SimulationState state = decode_checkpoint(bytes);
  EXPECT_EQ(inspect_checkpoint(bytes).format_version, kCheckpointFormatVersion);
  EXPECT_EQ(state.glass.origin_steps.size(), 4u);
  EXPECT_EQ(state.spec.temperatures, glass_run(44.0).temperatures);
  EXPECT_EQ(encode_checkpoint(state), bytes);
}

TEST(GlassProtocol, ScheduleErrorsNameTheKeyAndValue) {
  auto expect_refused = [](ExperimentSpec spec, const std::string& needle) {
    try {
      spec.validate();
      FAIL() << "accepted; wanted an error naming " << needle;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(needle), std::string::npos) << error.what();
    }
  };
  ExperimentSpec rising = glass_run(10.0);
  rising.temperatures = {0.01, 0.02};
  expect_refused(rising, "'temperatures[1]' = 0.02");
  ExperimentSpec none = glass_run(10.0);
  none.temperatures.clear();
  expect_refused(none, "'temperatures' has 0 values");
  ExperimentSpec negative = glass_run(10.0);
  negative.temperatures = {-0.01};
  expect_refused(negative, "'temperatures[0]' = -0.01");
  ExperimentSpec long_equilibration = glass_run(10.0);
  long_equilibration.equilibration_time = 20.0;
  expect_refused(long_equilibration, "'equilibration_time' = 20");
  ExperimentSpec ragged = glass_run(10.0);
  ragged.temperature_interval = 21.0;
  expect_refused(ragged, "'temperature_interval' = 21");
  ExperimentSpec shear;
  shear.phi = 0.9;
  shear.t_end = 10.0;
  shear.temperatures = {0.01};
  expect_refused(shear, "apply only in protocol 'glass'");
}

TEST(GlassProtocol, SpecAndSampleSurviveJson) {
  const ExperimentSpec spec = glass_run(10.0);
  nlohmann::json text = spec_to_json(spec);
  const ExperimentSpec back = spec_from_json(text);
  EXPECT_TRUE(same_trajectory(spec, back));
  EXPECT_EQ(back.t_end, spec.t_end);
  text["temperatures"] = {0.02, "hot"};
  try {
    spec_from_json(text);
    FAIL() << "a string temperature was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'temperatures[1]' = \"hot\""), std::string::npos)
        << error.what();
  }
  // The other protocols' JSON (and so their job ids) carry no schedule.
  ExperimentSpec shear;
  shear.phi = 0.9;
  shear.t_end = 10.0;
  EXPECT_FALSE(spec_to_json(shear).contains("temperatures"));

  Simulation simulation(glass_run(4.0));
  const std::vector<Sample> samples = run_all(simulation);
  const Sample read = sample_from_json(sample_to_json(samples.back()));
  expect_same_glass(read, samples.back());
}

TEST(GlassDensityModes, MatchTheDirectSum) {
  ParticleSystem system;
  system.box_x = 7.0;
  system.box_y = 9.0;
  system.resize(3);
  const double xs[] = {0.3, 4.1, 6.9}, ys[] = {8.7, 2.2, 5.0};
  for (int l = 0; l < 3; ++l) {
    system.x[l] = xs[l];
    system.y[l] = ys[l];
  }
  const WaveVectors vectors = half_plane_wave_vectors(system.box_x, system.box_y, 10.0);
  const std::vector<double> rho = density_modes(system, vectors);
  ASSERT_EQ(rho.size(), 2 * vectors.n.size());
  for (std::size_t v = 0; v < vectors.n.size(); ++v) {
    const double kx = 2.0 * M_PI * vectors.n[v] / system.box_x;
    const double ky = 2.0 * M_PI * vectors.m[v] / system.box_y;
    std::complex<double> direct = 0.0;
    for (int l = 0; l < 3; ++l) direct += std::polar(1.0, -(kx * xs[l] + ky * ys[l]));
    EXPECT_NEAR(rho[2 * v], direct.real(), 1e-12);
    EXPECT_NEAR(rho[2 * v + 1], direct.imag(), 1e-12);
    EXPECT_NEAR(vectors.magnitude[v], std::hypot(kx, ky), 1e-12);
    EXPECT_LT(vectors.magnitude[v], 10.0);
    EXPECT_TRUE(vectors.n[v] > 0 || vectors.m[v] > 0);  // half plane: k and -k once
  }
}

}  // namespace
}  // namespace shearflow
