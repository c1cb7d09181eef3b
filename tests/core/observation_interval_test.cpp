// The spec's observation_interval: how often a planar run is observed. It changes what
// the samples average, never the trajectory; an old spec keeps its JSON, id and
// checkpoint format; a run with another interval resumes bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "checkpoint.hpp"
#include "json/spec_json.hpp"
#include "simulation.hpp"

namespace shearflow {
namespace {

ExperimentSpec small_shear(double observation_interval) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.u = 0.364;
  spec.seed = 3;
  spec.L_y = 16.0;
  spec.aspect = 0.6;
  spec.dt = 0.04;
  spec.t_end = 400.0;
  spec.sample_interval = 20.0;
  spec.observation_interval = observation_interval;
  return spec;
}

std::vector<Sample> collect(Simulation& simulation, std::uint64_t max_steps = UINT64_MAX) {
  std::vector<Sample> samples;
  simulation.advance(max_steps, [&](const Sample& s) { samples.push_back(s); });
  return samples;
}

TEST(ObservationInterval, RoundsToWholeStepsThatDivideTheSample) {
  ExperimentSpec spec = small_shear(0.2);
  EXPECT_EQ(spec.steps_per_observation(), 5u);  // the first engine's stride at dt 0.04
  spec.observation_interval = 1.0;
  EXPECT_EQ(spec.steps_per_observation(), 25u);
  spec.observation_interval = 0.001;  // below one step: every step
  EXPECT_EQ(spec.steps_per_observation(), 1u);
  spec.observation_interval = 30.0;  // beyond the sample: once a sample
  EXPECT_EQ(spec.steps_per_observation(), 500u);
  spec.observation_interval = 0.28;  // 7 steps do not divide 500: down to 5
  EXPECT_EQ(spec.steps_per_observation(), 5u);
  spec.dt = 0.01;
  spec.sample_interval = 10.0;
  spec.observation_interval = 0.2;
  EXPECT_EQ(spec.steps_per_observation(), 20u);
}

TEST(ObservationInterval, ABadValueIsRefusedByName) {
  for (const double bad : std::vector<double>{0.0, -1.0, NAN, INFINITY}) {
    ExperimentSpec spec = small_shear(bad);
    try {
      spec.validate();
      ADD_FAILURE() << "accepted observation_interval = " << bad;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("observation_interval"), std::string::npos)
          << error.what();
    }
  }
  EXPECT_THROW(spec_from_json(
                   {{"phi", 0.9}, {"seed", 1}, {"t_end", 10.0}, {"observation_interval", "often"}}),
               std::invalid_argument);
}

TEST(ObservationInterval, AnOldSpecKeepsItsJsonAndItsCheckpointFormat) {
  const ExperimentSpec old = small_shear(0.2);
  EXPECT_FALSE(spec_to_json(old).contains("observation_interval"));
  EXPECT_EQ(checkpoint_format_version(old), kCheckpointFormatVersion);
  const ExperimentSpec rare = small_shear(1.0);
  const nlohmann::json object = spec_to_json(rare);
  EXPECT_EQ(object.at("observation_interval"), 1.0);
  EXPECT_EQ(spec_from_json(object).observation_interval, 1.0);
  EXPECT_EQ(checkpoint_format_version(rare), kObservationIntervalCheckpointFormatVersion);
  // Another interval is another job (its samples differ), not the same one extended.
  EXPECT_FALSE(same_trajectory(old, rare));
}

TEST(ObservationInterval, TheTrajectoryIsTheSameAtAnyIntervalOnlyTheAveragesDiffer) {
  Simulation often(small_shear(0.2));
  Simulation rarely(small_shear(1.0));
  const std::vector<Sample> a = collect(often);
  const std::vector<Sample> b = collect(rarely);
  ASSERT_EQ(a.size(), b.size());
  // The wall's displacement and the strain are positions, not averages: equal to the bit.
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].step, b[k].step);
    EXPECT_EQ(a[k].strain, b[k].strain) << k;
  }
  // Every particle ends where it ends: the checkpoints differ in their spec (and the
  // sums of the sample under way) only, so compare the systems they restore.
  const auto state_a = decode_checkpoint(often.checkpoint());
  const auto state_b = decode_checkpoint(rarely.checkpoint());
  EXPECT_EQ(state_a.system.x, state_b.system.x);
  EXPECT_EQ(state_a.system.y, state_b.system.y);
  EXPECT_EQ(state_a.system.vx, state_b.system.vx);
  EXPECT_EQ(state_a.system.vy, state_b.system.vy);
  EXPECT_EQ(state_b.spec.observation_interval, 1.0);
  // The averages differ (5 times fewer observations), but only a little.
  double largest = 0.0;
  bool any_differs = false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    any_differs = any_differs || a[k].kinetic_energy != b[k].kinetic_energy;
    largest = std::max(largest, std::abs(a[k].shear_stress - b[k].shear_stress));
  }
  EXPECT_TRUE(any_differs);
  EXPECT_LT(largest, 1e-3);
}

TEST(ObservationInterval, ARunObservedRarelyResumesBitExactly) {
  const ExperimentSpec spec = small_shear(1.0);
  Simulation straight(spec);
  const std::vector<Sample> reference = collect(straight);

  Simulation first(spec);
  std::vector<Sample> resumed = collect(first, 4013);  // mid-sample, between observations
  const auto middle = first.checkpoint();
  EXPECT_EQ(inspect_checkpoint(middle).format_version, kObservationIntervalCheckpointFormatVersion);
  EXPECT_EQ(inspect_checkpoint(middle).spec.observation_interval, 1.0);
  Simulation second = Simulation::resume(spec, middle);
  for (const Sample& s : collect(second)) resumed.push_back(s);
  ASSERT_EQ(resumed.size(), reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) {
    EXPECT_EQ(resumed[k].kinetic_energy, reference[k].kinetic_energy) << k;
    EXPECT_EQ(resumed[k].v_x, reference[k].v_x) << k;
  }
  EXPECT_EQ(second.checkpoint(), straight.checkpoint());
  // A checkpoint of another interval does not resume as this spec.
  EXPECT_THROW(Simulation::resume(small_shear(0.2), middle), std::invalid_argument);
}

}  // namespace
}  // namespace shearflow
