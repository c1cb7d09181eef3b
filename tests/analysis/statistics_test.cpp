#include "analysis/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace shearflow::analysis {
namespace {

TEST(RunningMean, MatchesTwoPassMeanAndStandardError) {
  const std::vector<double> values = {1.0, 2.0, 4.0, 7.0};
  const Estimate e = mean_with_error(values);
  // mean 3.5; sample variance ((2.5^2 + 1.5^2 + 0.5^2 + 3.5^2) / 3) = 7; se = sqrt(7 / 4).
  EXPECT_NEAR(e.mean, 3.5, 1e-14);
  EXPECT_NEAR(e.standard_error, std::sqrt(7.0 / 4.0), 1e-14);
  EXPECT_EQ(e.count, 4u);
}

TEST(RunningMean, StandardErrorIsNaNForOneValue) {
  const Estimate e = mean_with_error({5.0});
  EXPECT_EQ(e.mean, 5.0);
  EXPECT_TRUE(std::isnan(e.standard_error));
}

TEST(LateWindow, HoldsTheLastQuarterOfSampleTimes) {
  std::vector<double> times;
  for (int i = 1; i <= 10; ++i) times.push_back(10.0 * i);
  const TimeWindow w = late_window(times, 0.25);  // ceil(2.5) = 3 samples: 80, 90, 100
  EXPECT_EQ(w.t_start, 80.0);
  EXPECT_EQ(w.t_end, 100.0);
  EXPECT_THROW(late_window({}, 0.25), std::invalid_argument);
  EXPECT_THROW(late_window(times, 0.0), std::invalid_argument);
}

// AR(1) x_i = rho x_{i-1} + eps_i has Var(mean) -> sigma_eps^2 / ((1 - rho)^2 n): the
// naive error is too small by sqrt((1 + rho) / (1 - rho)); batch means recover it.
TEST(BatchMeans, RecoversStandardErrorOfCorrelatedSeries) {
  const double rho = 0.9, sigma = 1.0;
  const std::size_t n = 1u << 17;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, sigma);
  std::vector<double> x(n);
  double prev = gauss(rng) / std::sqrt(1.0 - rho * rho);
  for (auto& v : x) prev = v = rho * prev + gauss(rng);
  const double expected = sigma / (1.0 - rho) / std::sqrt(static_cast<double>(n));
  const double batch = batch_means_standard_error(x);
  // 362 batches: statistical error of the estimate ~4%, bias ~-1.3%; tolerance 12%.
  EXPECT_NEAR(batch, expected, 0.12 * expected);
  EXPECT_GT(batch, 3.0 * mean_with_error(x).standard_error);
}

TEST(BatchMeans, TimeAverageUsesOnlyTheWindow) {
  std::vector<double> t, v;
  for (int i = 0; i < 100; ++i) {
    t.push_back(i);
    v.push_back(i < 50 ? 100.0 : 2.0 + (i % 2 == 0 ? 0.5 : -0.5));
  }
  const Estimate e = time_average(t, v, {50.0, 99.0});
  EXPECT_NEAR(e.mean, 2.0, 1e-14);
  EXPECT_EQ(e.count, 50u);
  EXPECT_GE(e.standard_error, 0.0);
  EXPECT_THROW(time_average(t, {1.0}, {0.0, 1.0}), std::invalid_argument);
}

TEST(FitLine, RecoversSlopeAndInterceptWithTextbookErrors) {
  const std::vector<double> x = {0, 1, 2, 3};
  const std::vector<double> y = {1.1, 2.9, 5.1, 6.9};
  const LinearFit fit = fit_line(x, y);
  // Sxx = 5, Sxy = 9.8 -> slope 1.96, intercept 4 - 1.96 * 1.5 = 1.06.
  EXPECT_NEAR(fit.slope, 1.96, 1e-12);
  EXPECT_NEAR(fit.intercept, 1.06, 1e-12);
  // residuals 0.04, -0.12, 0.12, -0.04: RSS = 0.032; s^2 = 0.016; se(slope) = sqrt(s^2 / 5).
  EXPECT_NEAR(fit.residual_sum_of_squares, 0.032, 1e-12);
  EXPECT_NEAR(fit.slope_error, std::sqrt(0.016 / 5.0), 1e-12);
  EXPECT_NEAR(fit.intercept_error, std::sqrt(0.016 * (0.25 + 2.25 / 5.0)), 1e-12);
}

TEST(RunningLine, FoldedOneAtATimeGivesTheFitLineAnswer) {
  // Late times of a creeping strain: large t, small slope, noise; the co-moments keep
  // the digits that sums of t^2 would lose.
  std::vector<double> t, y;
  RunningLine line;
  for (int i = 0; i < 250; ++i) {
    t.push_back(15000.0 + 20.0 * i);
    y.push_back(7.0 + 4.5e-4 * (t.back() - 15000.0) + 1e-3 * std::sin(0.7 * i));
    line.add(t.back(), y.back());
  }
  const LinearFit batch = fit_line(t, y);
  const LinearFit running = line.fit();
  EXPECT_EQ(running.points, 250u);
  EXPECT_NEAR(running.slope, batch.slope, 1e-12 * std::abs(batch.slope));
  EXPECT_NEAR(running.intercept, batch.intercept, 1e-9 * std::abs(batch.intercept));
  EXPECT_NEAR(running.slope_error, batch.slope_error, 1e-6 * batch.slope_error);
  EXPECT_NEAR(running.residual_sum_of_squares, batch.residual_sum_of_squares,
              1e-6 * batch.residual_sum_of_squares);
  RunningLine one;
  one.add(1.0, 2.0);
  EXPECT_THROW(one.fit(), std::invalid_argument);
  one.add(1.0, 3.0);
  EXPECT_THROW(one.fit(), std::invalid_argument);  // all x equal
}

TEST(FitLine, ThroughOriginGivesTheSlope) {
  const LinearFit fit = fit_line_through_origin({1.0, 2.0, 3.0}, {2.0, 4.0, 6.0});
  EXPECT_NEAR(fit.slope, 2.0, 1e-14);
  EXPECT_NEAR(fit.slope_error, 0.0, 1e-14);
  EXPECT_THROW(fit_line_through_origin({0.0}, {1.0}), std::invalid_argument);
}

TEST(FitLine, ThroughOriginWeightsEachPointByItsWeight) {
  // slope = sum w x y / sum w x^2 = (1 * 1 * 1 + 4 * 2 * 3) / (1 + 4 * 4) = 25 / 17.
  const LinearFit fit = fit_line_through_origin({1.0, 2.0}, {1.0, 3.0}, {1.0, 4.0});
  EXPECT_NEAR(fit.slope, 25.0 / 17.0, 1e-14);
  const double s = 25.0 / 17.0;
  const double rss = (1.0 - s) * (1.0 - s) + 4.0 * (3.0 - 2.0 * s) * (3.0 - 2.0 * s);
  EXPECT_NEAR(fit.residual_sum_of_squares, rss, 1e-14);
  EXPECT_NEAR(fit.slope_error, std::sqrt(rss / 1.0 / 17.0), 1e-14);
  EXPECT_THROW(fit_line_through_origin({1.0, 2.0}, {1.0, 3.0}, {1.0, -1.0}), std::invalid_argument);
  EXPECT_THROW(fit_line_through_origin({1.0, 2.0}, {1.0, 3.0}, {1.0}), std::invalid_argument);
}

TEST(Jackknife, ErrorOfTheMeanFromLeaveOneOutMeans) {
  // Leave-one-out means of {1, 2, 3, 6}: 11/3, 10/3, 3, 2; their jackknife error equals
  // the ordinary standard error of the mean, sqrt(14 / 3 / 4).
  EXPECT_NEAR(jackknife_error({11.0 / 3.0, 10.0 / 3.0, 3.0, 2.0}), std::sqrt(14.0 / 12.0), 1e-14);
  EXPECT_TRUE(std::isnan(jackknife_error({1.0})));
}

TEST(ProfileMeanWithError, GivesEachBinsMeanAndStandardErrorOverProfiles) {
  // Bin 0: 1, 3 (mean 2, error 1); bin 1: 2, 2 (mean 2, error 0).
  const ProfileEstimate e = profile_mean_with_error({{1.0, 2.0}, {3.0, 2.0}});
  EXPECT_EQ(e.count, 2u);
  EXPECT_EQ(e.mean, (std::vector<double>{2.0, 2.0}));
  EXPECT_NEAR(e.standard_error[0], 1.0, 1e-15);
  EXPECT_NEAR(e.standard_error[1], 0.0, 1e-15);
  EXPECT_EQ(profile_mean_with_error({}).count, 0u);
  EXPECT_THROW(profile_mean_with_error({{1.0}, {1.0, 2.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
