#include "analysis/yield_stress.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace shearflow::analysis {
namespace {

// A stress-mode run: creeps to a stop below the (hidden) yield stress, flows above it.
YieldRun run_at(double stress, double sigma_yield, bool finished = true) {
  YieldRun run;
  run.stress = stress;
  run.finished = finished;
  for (int i = 0; i <= 100; ++i) {
    const double t = 100.0 * i;
    run.time.push_back(t);
    run.strain.push_back(stress >= sigma_yield ? 2e-3 * t : 2.0 * (1.0 - std::exp(-t / 500.0)));
  }
  return run;
}

TEST(YieldStress, SmallestFlowingStressWithItsBracket) {
  const double sigma = 1.7e-3;
  const std::vector<YieldRun> runs = {run_at(1.0e-3, sigma), run_at(1.57e-3, sigma),
                                      run_at(1.80e-3, sigma), run_at(3.0e-3, sigma)};
  EXPECT_EQ(yield_outcome(runs[1]), YieldOutcome::Stopped);
  EXPECT_EQ(yield_outcome(runs[2]), YieldOutcome::Flowed);
  const YieldStressEstimate e = yield_stress(runs);
  ASSERT_TRUE(e.sigma_0 && e.largest_stopped && e.smallest_flowed);
  EXPECT_EQ(*e.sigma_0, 1.80e-3);
  EXPECT_EQ(*e.largest_stopped, 1.57e-3);
  EXPECT_EQ(*e.smallest_flowed, 1.80e-3);
  EXPECT_TRUE(e.consistent);
}

TEST(YieldStress, ThresholdIsConfigurable) {
  // The flowing run reaches strain 20 at t = 10^4: past 10, not past 25.
  const std::vector<YieldRun> runs = {run_at(2e-3, 1e-3)};
  EXPECT_TRUE(yield_stress(runs, 10.0).sigma_0.has_value());
  EXPECT_FALSE(yield_stress(runs, 25.0).sigma_0.has_value());
}

TEST(YieldStress, UnfinishedRunBelowThresholdIsUndecided) {
  const std::vector<YieldRun> runs = {run_at(1e-3, 2e-3, false)};
  EXPECT_EQ(yield_outcome(runs[0]), YieldOutcome::Undecided);
  const YieldStressEstimate e = yield_stress(runs);
  EXPECT_FALSE(e.sigma_0.has_value());
  EXPECT_FALSE(e.largest_stopped.has_value());
}

TEST(YieldStress, FlagsAnInvertedBracket) {
  const std::vector<YieldRun> runs = {run_at(2e-3, 1e-3), run_at(3e-3, 4e-3)};
  EXPECT_FALSE(yield_stress(runs).consistent);
}

TEST(YieldTrial, ExpandsThenBisectsThenWaitsThenConverges) {
  YieldSearchOptions options;
  options.initial_stress = 1e-3;
  std::vector<YieldRun> runs;
  EXPECT_EQ(next_yield_trial(runs, options).state, YieldSearchState::Propose);
  EXPECT_EQ(next_yield_trial(runs, options).stress, 1e-3);

  runs.push_back(run_at(1e-3, 1.7e-3));  // stopped: double it
  EXPECT_EQ(next_yield_trial(runs, options).stress, 2e-3);
  runs.push_back(run_at(2e-3, 1.7e-3));  // flowed: bisect
  YieldTrial trial = next_yield_trial(runs, options);
  EXPECT_EQ(trial.state, YieldSearchState::Propose);
  EXPECT_NEAR(trial.stress, 1.5e-3, 1e-15);

  runs.push_back(run_at(1.5e-3, 1.7e-3, false));  // in progress inside the bracket
  runs.back().strain.assign(runs.back().strain.size(), 0.5);
  EXPECT_EQ(next_yield_trial(runs, options).state, YieldSearchState::Waiting);
}

TEST(YieldTrial, BisectionConvergesOnTheYieldStress) {
  const double sigma = 1.234e-3;
  YieldSearchOptions options;
  options.initial_stress = 1e-4;
  options.relative_tolerance = 0.01;
  std::vector<YieldRun> runs;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const YieldTrial trial = next_yield_trial(runs, options);
    ASSERT_NE(trial.state, YieldSearchState::Waiting);
    if (trial.state == YieldSearchState::Converged) break;
    runs.push_back(run_at(trial.stress, sigma));
  }
  EXPECT_EQ(next_yield_trial(runs, options).state, YieldSearchState::Converged);
  const YieldStressEstimate e = yield_stress(runs);
  ASSERT_TRUE(e.sigma_0 && e.largest_stopped);
  EXPECT_LT(*e.largest_stopped, sigma);
  EXPECT_GE(*e.sigma_0, sigma);
  EXPECT_NEAR(*e.sigma_0, sigma, 0.01 * sigma);
  EXPECT_LT(runs.size(), 15u);
}

TEST(YieldTrial, RejectsBadOptions) {
  YieldSearchOptions options;
  options.expansion = 1.0;
  EXPECT_THROW(next_yield_trial({}, options), std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
