#include "analysis/yield_stress.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace shearflow::analysis {
namespace {

constexpr double kTEnd = 20000.0;

// A seed's run sampled every 20 time units to kTEnd (or to `until` while running).
YieldRun curve_run(double stress, std::int64_t seed, const std::function<double(double)>& strain,
                   bool finished = true, double until = kTEnd) {
  std::vector<double> time, values;
  for (double t = 20.0; t <= until + 1e-9; t += 20.0) {
    time.push_back(t);
    values.push_back(strain(t));
  }
  return yield_run(stress, seed, kTEnd, time, values, finished);
}

// Transient flow that relaxes to a plateau at strain 2, with a small rattle of the wall.
double plateau(double t) {
  return 2.0 * (1.0 - std::exp(-t / 500.0)) + 1e-3 * std::sin(0.05 * t);
}
// Steady creep at 4.5e-4 per unit time, ending at strain 8 at t = 20000.
double creep(double t) {
  return -1.0 + 4.5e-4 * t;
}
// Flow past strain 10 at t = 10^4.
double flow(double t) {
  return 1e-3 * t;
}

TEST(YieldSeed, PlateauHasStopped) {
  const SeedOutcome seed = classify_seed(curve_run(1.5e-3, 1, plateau));
  EXPECT_EQ(seed.outcome, YieldOutcome::Stopped);
  EXPECT_NEAR(seed.final_strain, plateau(kTEnd), 1e-12);
  // Bound (10 - 2) / (10 * 20000) = 4e-5; the rattle leaves a slope well below it.
  EXPECT_NEAR(seed.rate_bound, (10.0 - plateau(kTEnd)) / (10.0 * kTEnd), 1e-15);
  EXPECT_LT(std::abs(seed.late_strain_rate), 1e-6);
}

TEST(YieldSeed, SteadyCreepBelowTheThresholdIsUndecidedNeverStopped) {
  const SeedOutcome seed = classify_seed(curve_run(1.7e-3, 1, creep));
  EXPECT_EQ(seed.outcome, YieldOutcome::Undecided);
  EXPECT_NEAR(seed.final_strain, 8.0, 1e-9);
  EXPECT_NEAR(seed.late_strain_rate, 4.5e-4, 1e-12);  // a straight line: the exact slope
  EXPECT_NEAR(seed.rate_bound, 2.0 / (10.0 * kTEnd), 1e-15);
}

TEST(YieldSeed, CreepTwiceAsLongPassesTheThresholdAndFlows) {
  std::vector<double> time, strain;
  for (double t = 20.0; t <= 2.0 * kTEnd; t += 20.0) {
    time.push_back(t);
    strain.push_back(creep(t));
  }
  EXPECT_EQ(classify_seed(yield_run(1.7e-3, 1, 2.0 * kTEnd, time, strain, true)).outcome,
            YieldOutcome::Flows);
}

TEST(YieldSeed, PassingTheThresholdAndGoingOnFlows) {
  const SeedOutcome seed = classify_seed(curve_run(2e-3, 1, flow));
  EXPECT_EQ(seed.outcome, YieldOutcome::Flows);
  // F = 10 / (10 * 20000) = 5e-5, twenty times below the slope 1e-3.
  EXPECT_NEAR(seed.flow_rate_bound, 10.0 / (10.0 * kTEnd), 1e-15);
  EXPECT_NEAR(seed.late_strain_rate, 1e-3, 1e-12);
  // Negative strain (stress applied in -x) counts by its magnitude.
  EXPECT_EQ(classify_seed(curve_run(2e-3, 1, [](double t) { return -flow(t); })).outcome,
            YieldOutcome::Flows);
}

TEST(YieldSeed, PassingTheThresholdWhileRunningIsUndecidedUntilTheRunEnds) {
  // Strain 12 at t = 12000 of 20000: it may still come to rest.
  EXPECT_EQ(classify_seed(curve_run(2e-3, 1, flow, false, 12000.0)).outcome,
            YieldOutcome::Undecided);
}

TEST(YieldSeed, PassingTheThresholdThenComingToRestHasStopped) {
  // Past strain 10 at t = 6000, then at rest at 10.5 (as seeds within 5 % of sigma_0 do),
  // with the wall's rattle.
  const auto arrested = [](double t) {
    return 10.5 * (1.0 - std::exp(-t / 2000.0)) + 1e-3 * std::sin(0.05 * t);
  };
  ASSERT_GT(arrested(0.5 * kTEnd), 10.0);
  const SeedOutcome seed = classify_seed(curve_run(1.6e-3, 1, arrested));
  EXPECT_EQ(seed.outcome, YieldOutcome::Stopped);
  // Past the threshold the bound is F / 10 = 5e-6; the late slope is below 1e-6.
  EXPECT_NEAR(seed.rate_bound, 10.0 / (100.0 * kTEnd), 1e-15);
  EXPECT_LT(std::abs(seed.late_strain_rate), 1e-6);
}

TEST(YieldSeed, CreepingSlowlyPastTheThresholdIsUndecided) {
  // Past 10 and still gaining 2e-5 per unit time: between F / 10 = 5e-6 and F = 5e-5.
  const auto slow = [](double t) { return 11.0 + 2e-5 * t; };
  EXPECT_EQ(classify_seed(curve_run(1.6e-3, 1, slow)).outcome, YieldOutcome::Undecided);
}

TEST(YieldSeed, ARunEndedOnceDecidedIsClassifiedByTheRuleThatEndedIt) {
  // Ended early (spec end_at decided): flowing at strain 20 (t = 20000 of a longer run),
  // at rest at strain 2; their late windows hold no sample of the t_end they did not reach.
  YieldRun flowing = curve_run(2e-3, 1, flow, true, 20000.0);
  flowing.late_start = 60000.0;
  flowing.late = {};
  flowing.ended_early = true;
  const SeedOutcome flows = classify_seed(flowing);
  EXPECT_EQ(flows.outcome, YieldOutcome::Flows);
  EXPECT_TRUE(flows.ended_early);
  YieldRun resting = curve_run(1e-3, 2, plateau, true, 6000.0);
  resting.late_start = 60000.0;
  resting.late = {};
  resting.ended_early = true;
  EXPECT_EQ(classify_seed(resting).outcome, YieldOutcome::Stopped);
  // Still running: undecided, whatever it will be.
  resting.finished = false;
  EXPECT_EQ(classify_seed(resting).outcome, YieldOutcome::Undecided);
}

TEST(YieldSeed, ThresholdIsConfigurable) {
  YieldCriterion criterion;
  criterion.strain_threshold = 25.0;  // flow() reaches 20 at t_end
  EXPECT_EQ(classify_seed(curve_run(2e-3, 1, flow), criterion).outcome, YieldOutcome::Undecided);
}

TEST(YieldSeed, RunningOrShortPlateauIsUndecided) {
  // Still running: its late window is not the last quarter of the run yet.
  EXPECT_EQ(classify_seed(curve_run(1e-3, 1, plateau, false, 16000.0)).outcome,
            YieldOutcome::Undecided);
  // Finished with fewer than min_late_samples samples after 0.75 t_end.
  const YieldRun sparse =
      yield_run(1e-3, 1, kTEnd, {1000.0, 15500.0, 20000.0}, {1.0, 1.0, 1.0}, true);
  EXPECT_EQ(classify_seed(sparse).outcome, YieldOutcome::Undecided);
  EXPECT_THROW(yield_run(1e-3, 1, kTEnd, {1.0}, {}, true), std::invalid_argument);
  EXPECT_THROW(yield_run(1e-3, 1, 0.0, {}, {}, true), std::invalid_argument);
}

// `flows`, `stopped` and `creeping` seeds at one stress, all finished.
std::vector<YieldRun> ensemble(double stress, int flows, int stopped, int creeping) {
  std::vector<YieldRun> seeds;
  std::int64_t seed = 0;
  for (int i = 0; i < flows; ++i) seeds.push_back(curve_run(stress, ++seed, flow));
  for (int i = 0; i < stopped; ++i) seeds.push_back(curve_run(stress, ++seed, plateau));
  for (int i = 0; i < creeping; ++i) seeds.push_back(curve_run(stress, ++seed, creep));
  return seeds;
}

TEST(YieldStress, MixedEnsembleFollowsTheMajorityRule) {
  // At least half flow: flows, whatever the undecided seeds become.
  StressOutcome s = classify_stress(1.7e-3, ensemble(1.7e-3, 25, 20, 5));
  EXPECT_EQ(s.outcome, YieldOutcome::Flows);
  EXPECT_EQ(s.flows, 25u);
  EXPECT_EQ(s.stopped, 20u);
  EXPECT_EQ(s.undecided, 5u);
  EXPECT_EQ(s.seeds.size(), 50u);
  // More than half stopped: stopped.
  EXPECT_EQ(classify_stress(1.7e-3, ensemble(1.7e-3, 20, 26, 4)).outcome, YieldOutcome::Stopped);
  // Neither: undecided, and no seed is running, so only a longer run can decide it.
  s = classify_stress(1.7e-3, ensemble(1.7e-3, 20, 25, 5));
  EXPECT_EQ(s.outcome, YieldOutcome::Undecided);
  EXPECT_FALSE(s.pending);
  // A tie with every seed decided is decided (flows): an open stress has undecided seeds.
  EXPECT_EQ(stress_outcome(25, 25, 0), YieldOutcome::Flows);
  EXPECT_EQ(stress_outcome(0, 0, 0), YieldOutcome::Undecided);
  EXPECT_THROW(classify_stress(1.8e-3, ensemble(1.7e-3, 1, 0, 0)), std::invalid_argument);
}

TEST(YieldStress, BracketIgnoresUndecidedStresses) {
  // 1.57e-3 and 1.70e-3 creep (undecided): the ensemble mean of such runs is below 10 at
  // t_end, which is not "stopped".
  std::vector<YieldRun> runs;
  for (const auto& part :
       {ensemble(1.0e-3, 0, 3, 0), ensemble(1.5e-3, 0, 3, 0), ensemble(1.57e-3, 0, 1, 2),
        ensemble(1.7e-3, 1, 0, 2), ensemble(1.8e-3, 3, 0, 0), ensemble(2.5e-3, 3, 0, 0)}) {
    runs.insert(runs.end(), part.begin(), part.end());
  }
  const auto stresses = classify_stresses(runs);
  ASSERT_EQ(stresses.size(), 6u);
  EXPECT_EQ(stresses[2].outcome, YieldOutcome::Undecided);
  EXPECT_EQ(stresses[3].outcome, YieldOutcome::Undecided);
  const YieldStressEstimate e = yield_stress(stresses);
  ASSERT_TRUE(e.sigma_0 && e.largest_stopped && e.smallest_flowed);
  EXPECT_EQ(*e.sigma_0, 1.8e-3);
  EXPECT_EQ(*e.largest_stopped, 1.5e-3);
  EXPECT_EQ(e.open_stresses, (std::vector<double>{1.57e-3, 1.7e-3}));
  EXPECT_TRUE(e.consistent);
}

TEST(YieldStress, FlagsAnInvertedBracket) {
  const auto stresses = classify_stresses({curve_run(2e-3, 1, flow), curve_run(3e-3, 1, plateau)});
  EXPECT_FALSE(yield_stress(stresses).consistent);
}

// Every seed of a stress-mode run: stops below the (hidden) yield stress, flows above.
std::vector<StressOutcome> with_run_at(std::vector<StressOutcome> stresses, double stress,
                                       double sigma_yield) {
  stresses.push_back(
      classify_stress(stress, {curve_run(stress, 1, stress >= sigma_yield ? flow : plateau)}));
  return stresses;
}

TEST(YieldTrial, ExpandsThenBisectsThenWaitsOrExtends) {
  YieldSearchOptions options;
  options.initial_stress = 1e-3;
  std::vector<StressOutcome> stresses;
  EXPECT_EQ(next_yield_trial(stresses, options).state, YieldSearchState::Propose);
  EXPECT_EQ(next_yield_trial(stresses, options).stress, 1e-3);

  stresses = with_run_at(stresses, 1e-3, 1.7e-3);  // stopped: double it
  EXPECT_EQ(next_yield_trial(stresses, options).stress, 2e-3);
  stresses = with_run_at(stresses, 2e-3, 1.7e-3);  // flows: bisect
  YieldTrial trial = next_yield_trial(stresses, options);
  EXPECT_EQ(trial.state, YieldSearchState::Propose);
  EXPECT_NEAR(trial.stress, 1.5e-3, 1e-15);

  // Running inside the bracket: wait for it.
  std::vector<StressOutcome> running = stresses;
  running.push_back(classify_stress(1.5e-3, {curve_run(1.5e-3, 1, plateau, false, 5000.0)}));
  trial = next_yield_trial(running, options);
  EXPECT_EQ(trial.state, YieldSearchState::Waiting);
  EXPECT_EQ(trial.stress, 1.5e-3);
  // Finished, still creeping inside the bracket: run it longer.
  stresses.push_back(classify_stress(1.5e-3, {curve_run(1.5e-3, 1, creep)}));
  trial = next_yield_trial(stresses, options);
  EXPECT_EQ(trial.state, YieldSearchState::Extend);
  EXPECT_EQ(trial.stress, 1.5e-3);
}

TEST(YieldTrial, BisectionConvergesOnTheYieldStress) {
  const double sigma = 1.234e-3;
  YieldSearchOptions options;
  options.initial_stress = 1e-4;
  options.relative_tolerance = 0.01;
  std::vector<StressOutcome> stresses;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const YieldTrial trial = next_yield_trial(stresses, options);
    ASSERT_EQ(trial.state == YieldSearchState::Waiting || trial.state == YieldSearchState::Extend,
              false);
    if (trial.state == YieldSearchState::Converged) break;
    stresses = with_run_at(stresses, trial.stress, sigma);
  }
  EXPECT_EQ(next_yield_trial(stresses, options).state, YieldSearchState::Converged);
  const YieldStressEstimate e = yield_stress(stresses);
  ASSERT_TRUE(e.sigma_0 && e.largest_stopped);
  EXPECT_LT(*e.largest_stopped, sigma);
  EXPECT_GE(*e.sigma_0, sigma);
  EXPECT_NEAR(*e.sigma_0, sigma, 0.01 * sigma);
  EXPECT_LT(stresses.size(), 15u);
}

TEST(YieldTrial, RejectsBadOptions) {
  YieldSearchOptions options;
  options.expansion = 1.0;
  EXPECT_THROW(next_yield_trial({}, options), std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
