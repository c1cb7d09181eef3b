#include "run_end.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "checkpoint.hpp"
#include "simulation.hpp"

namespace shearflow {
namespace {

// Feeds strain(t) sampled every 20 time units up to t_end; returns the decision and the
// time of the sample that made it (NaN while open).
struct Replay {
  RunDecision decision = RunDecision::Open;
  double time = NAN;
};
template <typename Strain>
Replay replay(Strain strain, double t_end) {
  RunEndState state;
  for (double t = 20.0; t <= t_end; t += 20.0) {
    if (update_run_end(state, t, strain(t)) != RunDecision::Open) return {state.decision, t};
  }
  return {};
}

TEST(RunEnd, AStrainThatReachesTwiceTheThresholdFlowsThere) {
  const Replay flowing = replay([](double t) { return 1e-3 * t; }, 80000.0);
  EXPECT_EQ(flowing.decision, RunDecision::Flows);
  EXPECT_DOUBLE_EQ(flowing.time, 20000.0);  // strain 20 at t = 20000
  // Under a stress in -x the strain is negative.
  EXPECT_EQ(replay([](double t) { return -1e-3 * t; }, 80000.0).decision, RunDecision::Flows);
}

TEST(RunEnd, APlateauThatJigglesWithinTheBandHasStoppedAtTheEndOfItsFirstQuietWindow) {
  // Rises to 0.3 by t = 3000, then jiggles by +-1e-3 (a range of 2e-3, inside 5e-3).
  const Replay rest = replay(
      [](double t) { return t < 3000.0 ? 1e-4 * t : 0.3 + 1e-3 * std::sin(t / 37.0); }, 80000.0);
  EXPECT_EQ(rest.decision, RunDecision::Stopped);
  // The windows are [0, 2000], [2000, 4000], [4000, 6000]: the first one wholly at rest.
  EXPECT_DOUBLE_EQ(rest.time, 6000.0);
}

TEST(RunEnd, ASteadyCreepIsNeverStopped) {
  // 5e-6 per time unit: 1e-2 per window, twice the band; it reaches strain 0.4 only.
  EXPECT_EQ(replay([](double t) { return 5e-6 * t; }, 80000.0).decision, RunDecision::Open);
}

TEST(RunEnd, ASeedAtRestPastTheThresholdIsLeftToItsTEnd) {
  // Arrested at strain 11: not stopped below the threshold, not flowing to 20.
  EXPECT_EQ(replay([](double t) { return std::min(1e-3 * t, 11.0); }, 80000.0).decision,
            RunDecision::Open);
}

TEST(RunEnd, ADecidedRunStaysDecided) {
  RunEndState state;
  EXPECT_EQ(update_run_end(state, 20.0, 25.0), RunDecision::Flows);
  EXPECT_EQ(update_run_end(state, 40.0, 0.0), RunDecision::Flows);
}

ExperimentSpec yield_run(double stress) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 1;
  spec.mode = DriveMode::Stress;
  spec.stress = stress;
  spec.L_y = 16.0;
  spec.aspect = 0.6;
  spec.dt = 0.04;
  spec.t_end = 100000.0;
  spec.sample_interval = 20.0;
  spec.end_at = RunEnd::Decided;
  return spec;
}

std::vector<Sample> collect(Simulation& simulation, std::uint64_t max_steps = UINT64_MAX) {
  std::vector<Sample> samples;
  simulation.advance(max_steps, [&](const Sample& s) { samples.push_back(s); });
  return samples;
}

TEST(RunEnd, AYieldRunAboveItsYieldStressEndsOnceItsStrainReachesTwenty) {
  Simulation simulation(yield_run(4e-3));  // 198 disks: flows at about 8e-3 per time unit
  const std::vector<Sample> samples = collect(simulation);
  ASSERT_FALSE(samples.empty());
  EXPECT_TRUE(simulation.finished());
  EXPECT_EQ(simulation.decision(), RunDecision::Flows);
  EXPECT_GE(samples.back().strain, 20.0);
  EXPECT_LT(samples[samples.size() - 2].strain, 20.0);
  EXPECT_LT(simulation.time(), simulation.spec().t_end);
  EXPECT_EQ(simulation.samples_done(), samples.size());
  // Advancing a decided run does nothing.
  EXPECT_EQ(simulation.advance(1000, nullptr), 0u);
}

TEST(RunEnd, AYieldRunFarBelowItsYieldStressEndsOnceAtRest) {
  Simulation simulation(yield_run(5e-4));
  const std::vector<Sample> samples = collect(simulation);
  EXPECT_EQ(simulation.decision(), RunDecision::Stopped);
  EXPECT_LT(std::abs(samples.back().strain), kYieldStrain);
  EXPECT_LT(simulation.time(), simulation.spec().t_end);
}

TEST(RunEnd, ADecidedRunResumesBitExactlyAndItsCheckpointSaysSo) {
  const ExperimentSpec spec = yield_run(4e-3);
  Simulation straight(spec);
  const std::vector<Sample> reference = collect(straight);

  Simulation first(spec);
  std::vector<Sample> resumed = collect(first, 30011);  // mid-interval, mid-window
  const auto middle = first.checkpoint();
  EXPECT_EQ(inspect_checkpoint(middle).format_version, kDecidedEndCheckpointFormatVersion);
  EXPECT_EQ(inspect_checkpoint(middle).decision, RunDecision::Open);
  Simulation second = Simulation::resume(spec, middle);
  for (const Sample& s : collect(second)) resumed.push_back(s);
  ASSERT_EQ(resumed.size(), reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) {
    EXPECT_EQ(resumed[k].step, reference[k].step);
    EXPECT_EQ(resumed[k].strain, reference[k].strain);
  }
  const auto last = second.checkpoint();
  EXPECT_EQ(last, straight.checkpoint());
  const CheckpointInfo info = inspect_checkpoint(last);
  EXPECT_EQ(info.decision, RunDecision::Flows);
  EXPECT_EQ(info.samples_done, reference.size());
  // The final checkpoint resumes as a finished run, and so does it under a later t_end.
  ExperimentSpec later = spec;
  later.t_end = 200000.0;
  EXPECT_TRUE(Simulation::resume(later, last).finished());
}

TEST(RunEnd, ARunToTEndStillWritesVersionThree) {
  ExperimentSpec spec = yield_run(4e-3);
  spec.end_at = RunEnd::TEnd;
  spec.t_end = 40.0;
  Simulation simulation(spec);
  collect(simulation);
  const CheckpointInfo info = inspect_checkpoint(simulation.checkpoint());
  EXPECT_EQ(info.format_version, kCheckpointFormatVersion);
  EXPECT_EQ(info.decision, RunDecision::Open);
}

TEST(RunEnd, OnlyAPlanarStressControlledShearRunMayEndOnceDecided) {
  ExperimentSpec velocity;
  velocity.phi = 0.9;
  velocity.seed = 1;
  velocity.u = 0.1;
  velocity.t_end = 10.0;
  velocity.end_at = RunEnd::Decided;
  try {
    velocity.validate();
    FAIL() << "end_at decided in mode velocity was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'end_at' = \"decided\" needs mode 'stress'"),
              std::string::npos)
        << error.what();
  }
  EXPECT_THROW(parse_run_end("early"), std::invalid_argument);
  EXPECT_EQ(parse_run_end(to_string(RunEnd::Decided)), RunEnd::Decided);
}

}  // namespace
}  // namespace shearflow
