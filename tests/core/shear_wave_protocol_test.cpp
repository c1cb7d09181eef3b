#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "json/spec_json.hpp"
#include "packing.hpp"
#include "simulation.hpp"

namespace shearflow {
namespace {

ExperimentSpec quiescent(double t_end) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 21;
  spec.L_y = 16.0;
  spec.aspect = 1.0;
  spec.t_end = t_end;
  spec.sample_interval = 1.0;
  spec.protocol = Protocol::ShearWave;
  return spec;
}

TEST(ShearWaveProtocol, SamplesCarryTheTransverseCurrentAndTheModulus) {
  Simulation simulation(quiescent(50.0));
  std::vector<Sample> samples;
  simulation.advance(UINT64_MAX, [&](const Sample& s) { samples.push_back(s); });
  ASSERT_EQ(samples.size(), 50u);
  for (const Sample& s : samples) {
    ASSERT_EQ(s.transverse_current.size(), 2u * kShearWaveModes);
    EXPECT_GT(s.shear_modulus, 0.0);
    EXPECT_EQ(s.shear_modulus, samples.front().shear_modulus);
  }
  // Undamped and linear: the kinetic energy per particle stays of order T (equipartition
  // with the potential energy of the vibrations halves it on average).
  EXPECT_NEAR(samples.back().kinetic_energy, 0.5 * kShearWaveTemperature,
              0.3 * kShearWaveTemperature);
  EXPECT_EQ(simulation.system().count(ParticleRole::Bulk), simulation.system().size());
}

TEST(ShearWaveProtocol, ResumeIsBitExact) {
  Simulation straight(quiescent(20.0));
  std::vector<Sample> reference;
  straight.advance(UINT64_MAX, [&](const Sample& s) { reference.push_back(s); });
  Simulation first(quiescent(20.0));
  std::vector<Sample> resumed;
  first.advance(777, [&](const Sample& s) { resumed.push_back(s); });
  Simulation second = Simulation::resume(quiescent(20.0), first.checkpoint());
  second.advance(UINT64_MAX, [&](const Sample& s) { resumed.push_back(s); });
  ASSERT_EQ(resumed.size(), reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) {
    EXPECT_EQ(resumed[k].transverse_current, reference[k].transverse_current);
    EXPECT_EQ(resumed[k].v_y, reference[k].v_y);
  }
}

// A shear checkpoint cannot continue as a shear-wave run of the same packing.
TEST(ShearWaveProtocol, CheckpointOfTheOtherProtocolIsRefused) {
  ExperimentSpec shear = quiescent(5.0);
  shear.protocol = Protocol::Shear;
  Simulation simulation(shear);
  simulation.advance(10, nullptr);
  EXPECT_THROW(Simulation::resume(quiescent(5.0), simulation.checkpoint()), std::invalid_argument);
}

// The static modulus is linear response: halving the strain gives the same G.
TEST(ShearWaveProtocol, StaticShearModulusIsLinearResponse) {
  ExperimentSpec spec = quiescent(1.0);
  Rng rng(spec.seed);
  const ParticleSystem walled = prepare_packing(spec, rng).system;
  const double g = static_shear_modulus(walled, spec.L_y, 1e-4);
  const double g_half = static_shear_modulus(walled, spec.L_y, 5e-5);
  EXPECT_GT(g, 0.0);
  EXPECT_NEAR(g_half / g, 1.0, 0.02);
}

TEST(ShearWaveProtocol, SpecKeyIsValidated) {
  nlohmann::json spec = {{"phi", 0.9}, {"seed", 1}, {"t_end", 10.0}, {"protocol", "waves"}};
  EXPECT_THROW(spec_from_json(spec), std::invalid_argument);
  spec["protocol"] = "shear_wave";
  spec["u"] = 0.1;
  try {
    spec_from_json(spec);
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'u'"), std::string::npos);
  }
  spec.erase("u");
  EXPECT_EQ(spec_from_json(spec).protocol, Protocol::ShearWave);
}

}  // namespace
}  // namespace shearflow
