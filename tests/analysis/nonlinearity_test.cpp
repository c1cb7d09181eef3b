#include "analysis/nonlinearity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "analysis/ensemble.hpp"
#include "synthetic_samples.hpp"

namespace shearflow::analysis {
namespace {

using testing::central_shape_factor;
using testing::relaxing_seed;

constexpr std::size_t kBins = 26;  // L_y = 72.7 in bins of about 2.8

// v_x relaxing at rate 1/tau: <Delta(t)>_y = c D0 exp(-t / tau), so it falls below 0.05
// at t_l = tau ln(c D0 / 0.05).
TEST(Nonlinearity, RelaxingProfileGivesKnownLinearizationTime) {
  const double u = 0.364, tau = 1000.0, D0 = 0.8, interval = 10.0;
  std::mt19937_64 rng(1);
  const std::vector<std::vector<Sample>> seeds(
      3, relaxing_seed(u, tau, D0, kBins, interval, 20.0 * tau, 0.0, rng));
  const auto curve = degree_of_nonlinearity(ensemble_average(seeds));

  const double c = central_shape_factor(kBins, 1);
  EXPECT_EQ(curve.first_bin, 1u);
  EXPECT_EQ(curve.last_bin, kBins - 1);
  EXPECT_NEAR(curve.reference_window.t_start, 15.0 * tau + interval, 1e-6);
  EXPECT_EQ(curve.seeds.front(), 3u);
  EXPECT_NEAR(curve.delta[99], c * D0 * std::exp(-1.0), 1e-6);  // t = 1000

  const auto t_l = linearization_time(curve);
  ASSERT_TRUE(t_l.has_value());
  // Linear interpolation of an exponential over 10 time units: error < 0.1.
  EXPECT_NEAR(*t_l, tau * std::log(c * D0 / 0.05), 0.1);

  const auto t_l_strict = linearization_time(curve, 0.01);
  ASSERT_TRUE(t_l_strict.has_value());
  EXPECT_NEAR(*t_l_strict, tau * std::log(c * D0 / 0.01), 0.1);
}

TEST(Nonlinearity, ExcludedWallBinsChangeTheSpatialAverage) {
  const double u = 1.0, tau = 100.0, D0 = 1.0;
  std::mt19937_64 rng(2);
  const std::vector<std::vector<Sample>> seeds = {
      relaxing_seed(u, tau, D0, kBins, 1.0, 20.0 * tau, 0.0, rng)};
  NonlinearityOptions options;
  options.excluded_bins = 3;
  const auto curve = degree_of_nonlinearity(ensemble_average(seeds), options);
  const double c = central_shape_factor(kBins, 3);
  EXPECT_NEAR(*linearization_time(curve), tau * std::log(c * D0 / 0.05), 0.01);

  options.excluded_bins = kBins / 2;
  EXPECT_THROW(degree_of_nonlinearity(ensemble_average(seeds), options), std::invalid_argument);
}

TEST(Nonlinearity, CallerSetsTheReferenceWindow) {
  // Reference taken while the profile is still nonlinear: Delta is measured against it.
  const double tau = 100.0;
  std::mt19937_64 rng(3);
  const std::vector<std::vector<Sample>> seeds = {
      relaxing_seed(1.0, tau, 0.5, kBins, 1.0, 2000.0, 0.0, rng)};
  NonlinearityOptions options;
  options.reference_window = TimeWindow{100.0, 100.0};
  const auto curve = degree_of_nonlinearity(ensemble_average(seeds), options);
  EXPECT_NEAR(curve.delta[99], 0.0, 1e-12);  // t = 100 is the reference itself
  EXPECT_GT(curve.delta.back(), 0.05);       // the linear end differs from it

  options.reference_window = TimeWindow{5000.0, 6000.0};
  EXPECT_THROW(degree_of_nonlinearity(ensemble_average(seeds), options), std::invalid_argument);
}

TEST(Nonlinearity, CrossingInsideTheReferenceWindowIsUnresolved) {
  // 10% above linear until t = 800, linear after, samples every 10 up to 1000: the
  // default window [760, 1000] holds 4 nonlinear samples, so the reference is 1.016 x
  // linear and Delta drops from 0.083 to 0.016 between t = 790 and 800, inside the window.
  std::vector<double> time;
  std::vector<std::vector<double>> v_x;
  for (int i = 1; i <= 100; ++i) {
    time.push_back(10.0 * i);
    std::vector<double> profile;
    for (int b = 0; b < 26; ++b) profile.push_back((b + 0.5) * (time.back() < 800.0 ? 1.1 : 1.0));
    v_x.push_back(profile);
  }
  const auto curve = degree_of_nonlinearity(time, v_x);
  EXPECT_NEAR(curve.reference_window.t_start, 760.0, 1e-12);
  const auto t_l = linearization_time(curve);
  ASSERT_TRUE(t_l.has_value());
  EXPECT_GT(*t_l, 790.0);
  EXPECT_EQ(linearization_checks(t_l, 0.0, 0.0, curve.reference_window, 0.05),
            std::vector<Unresolved>{Unresolved::ReferenceWindow});
  EXPECT_STREQ(unresolved_name(Unresolved::ReferenceWindow), "reference_window");
  // The window [760, 1000] of samples 10 apart would have to start at 2 t_l > 1580: the
  // last 25 % of a run to the returned time (checked against late_window itself).
  const auto last = last_sample_for_reference(*t_l, time.front(), 10.0, 0.25);
  ASSERT_TRUE(last.has_value());
  std::vector<double> longer;
  for (double t = time.front(); t <= *last + 1e-9; t += 10.0) longer.push_back(t);
  EXPECT_GE(late_window(longer, 0.25).t_start, 2.0 * *t_l);
  longer.pop_back();
  EXPECT_LT(late_window(longer, 0.25).t_start, 2.0 * *t_l);
  EXPECT_FALSE(last_sample_for_reference(*t_l, time.front(), 10.0, 1.0).has_value());
  EXPECT_THROW(last_sample_for_reference(*t_l, time.front(), 0.0, 0.25), std::invalid_argument);
}

// The same step at t = 200 of a run to 1000: t_l = 200 <= 760 / 2, the reference window
// holds only the settled profile, and the row is resolved.
TEST(Nonlinearity, CrossingWellBeforeTheReferenceWindowIsResolved) {
  std::vector<double> time;
  std::vector<std::vector<double>> v_x;
  for (int i = 1; i <= 100; ++i) {
    time.push_back(10.0 * i);
    std::vector<double> profile;
    for (int b = 0; b < 26; ++b) profile.push_back((b + 0.5) * (time.back() < 200.0 ? 1.1 : 1.0));
    v_x.push_back(profile);
  }
  const auto curve = degree_of_nonlinearity(time, v_x);
  const auto t_l = linearization_time(curve);
  ASSERT_TRUE(t_l.has_value());
  EXPECT_NEAR(*t_l, 195.0, 1e-9);  // Delta 0.1 at t = 190, 0 at 200
  EXPECT_TRUE(linearization_checks(t_l, 0.0, 0.0, curve.reference_window, 0.05).empty());
  // The other two checks, each at half the threshold; a t_l not reached has no window check.
  EXPECT_EQ(linearization_checks(t_l, 0.025, 0.01, curve.reference_window, 0.05),
            std::vector<Unresolved>{Unresolved::NoiseFloor});
  EXPECT_EQ(linearization_checks(std::nullopt, 0.0, 0.03, curve.reference_window, 0.05),
            std::vector<Unresolved>{Unresolved::ReferenceDrift});
  EXPECT_TRUE(
      linearization_checks(990.0, 0.0, 0.0, std::nullopt, 0.05).empty());  // fixed reference
  // A t_l whose jackknife error reaches its value is not determined by the seeds (u = 0.0364
  // at 50 seeds: 3063 +- 33146); just below its value, or with no error (one group), it is.
  EXPECT_EQ(linearization_checks(t_l, 0.0, 0.0, curve.reference_window, 0.05, *t_l),
            std::vector<Unresolved>{Unresolved::SeedSpread});
  EXPECT_STREQ(unresolved_name(Unresolved::SeedSpread), "seed_spread");
  EXPECT_TRUE(
      linearization_checks(t_l, 0.0, 0.0, curve.reference_window, 0.05, 0.99 * *t_l).empty());
  EXPECT_TRUE(
      linearization_checks(std::nullopt, 0.0, 0.0, curve.reference_window, 0.05, 1e9).empty());
}

TEST(MeanSignedNonlinearity, IsPositiveBelowAndNegativeAboveTheReference) {
  const std::vector<double> reference = {0.0, 1.0, 2.0, 3.0};
  EXPECT_NEAR(mean_signed_nonlinearity({0.0, 0.9, 1.8, 0.0}, reference, 1), 0.1, 1e-14);
  EXPECT_NEAR(mean_signed_nonlinearity({0.0, 1.1, 2.2, 0.0}, reference, 1), -0.1, 1e-14);
  // Above in one bin, below in the other: the signed mean cancels, |Delta| does not.
  EXPECT_NEAR(mean_signed_nonlinearity({0.0, 1.1, 1.8, 0.0}, reference, 1), 0.0, 1e-14);
  EXPECT_NEAR(mean_nonlinearity({0.0, 1.1, 1.8, 0.0}, reference, 1), 0.1, 1e-14);
  EXPECT_THROW(mean_signed_nonlinearity({1.0}, reference, 1), std::invalid_argument);
}

TEST(Nonlinearity, ReferenceDriftFlagsAWindowThatIsNotSteady) {
  const double tau = 1000.0;
  std::mt19937_64 rng(4);
  const std::vector<std::vector<Sample>> converged = {
      relaxing_seed(1.0, tau, 0.8, kBins, 10.0, 20.0 * tau, 0.0, rng)};
  EXPECT_LT(degree_of_nonlinearity(ensemble_average(converged)).reference_drift, 1e-5);
  // Stopped at t = tau / 2: D drifts from ~0.53 to ~0.50 across the window.
  const std::vector<std::vector<Sample>> short_run = {
      relaxing_seed(1.0, tau, 0.8, kBins, 10.0, 0.5 * tau, 0.0, rng)};
  EXPECT_GT(degree_of_nonlinearity(ensemble_average(short_run)).reference_drift, 0.01);
}

TEST(LinearizationTime, NotReachedWhileTheLastSampleIsAboveThreshold) {
  EXPECT_FALSE(linearization_time({1, 2, 3}, {0.3, 0.1, 0.06}).has_value());
  EXPECT_FALSE(linearization_time({}, {}).has_value());
}

TEST(LinearizationTime, TakesTheLastCrossingAndInterpolates) {
  // Dips below at t = 2, comes back above at t = 3, stays below from t = 4.
  const auto t_l = linearization_time({1, 2, 3, 4, 5}, {0.3, 0.04, 0.07, 0.03, 0.02});
  ASSERT_TRUE(t_l.has_value());
  EXPECT_NEAR(*t_l, 3.0 + (0.07 - 0.05) / (0.07 - 0.03), 1e-14);
}

TEST(LinearizationTime, AlwaysBelowGivesTheFirstSampleTime) {
  EXPECT_EQ(*linearization_time({5, 6, 7}, {0.01, 0.02, 0.0}), 5.0);
}

TEST(MeanNonlinearity, SkipsBinsWhereTheReferenceVanishes) {
  // Bins 0 and 3 excluded; bin 1 has zero reference; bin 2 is 20% off.
  EXPECT_NEAR(mean_nonlinearity({0.0, 1.0, 1.2, 9.0}, {0.0, 0.0, 1.0, 1.0}, 1), 0.2, 1e-14);
  EXPECT_THROW(mean_nonlinearity({1.0}, {1.0, 2.0}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
