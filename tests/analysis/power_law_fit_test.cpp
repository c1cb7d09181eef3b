#include "analysis/power_law_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace shearflow::analysis {
namespace {

// The paper's seven boundary velocities u = gamma_dot L_y (L_y = 72.7).
const std::vector<double> kU = {0.00727, 0.0145, 0.0364, 0.0727, 0.145, 0.364, 0.727};
constexpr double kTs = 470.0, kA = 4000.0, kUl = 0.004, kBeta = 0.48;

double eq6(double u) {
  return kTs + kA * std::pow(u - kUl, kBeta);
}

TEST(PowerLawFit, RecoversExactEquation6) {
  std::vector<double> t_l;
  for (double u : kU) t_l.push_back(eq6(u));
  const PowerLawFit fit = fit_linearization_power_law(kU, t_l, kTs);
  EXPECT_NEAR(fit.beta, kBeta, 1e-6);
  EXPECT_NEAR(fit.u_l, kUl, 1e-7);
  EXPECT_NEAR(fit.A, kA, 1e-6 * kA);
  EXPECT_NEAR(fit.residual_sum_of_squares, 0.0, 1e-12);
  EXPECT_EQ(fit.points, kU.size());
}

TEST(PowerLawFit, RecoversZeroThresholdAtTheBoundOfTheSearch) {
  std::vector<double> t_l;
  for (double u : kU) t_l.push_back(kTs + kA * std::pow(u, kBeta));
  const PowerLawFit fit = fit_linearization_power_law(kU, t_l, kTs);
  EXPECT_NEAR(fit.beta, kBeta, 1e-4);
  EXPECT_NEAR(fit.u_l, 0.0, 1e-5);
}

TEST(PowerLawFit, LeavesOutPointsAtOrBelowTs) {
  std::vector<double> u = kU, t_l;
  for (double v : kU) t_l.push_back(eq6(v));
  u.insert(u.begin(), 0.002);  // u < u_l: linear right after t_s
  t_l.insert(t_l.begin(), kTs);
  const PowerLawFit fit = fit_linearization_power_law(u, t_l, kTs);
  EXPECT_EQ(fit.points, kU.size());
  EXPECT_NEAR(fit.beta, kBeta, 1e-6);
}

TEST(PowerLawFit, RejectsTooFewPointsAndABadBound) {
  EXPECT_THROW(fit_linearization_power_law({0.1, 0.2}, {600.0, 700.0}, kTs), std::invalid_argument);
  PowerLawFitOptions options;
  options.u_l_min = 0.01;
  std::vector<double> t_l;
  for (double u : kU) t_l.push_back(eq6(u));
  EXPECT_THROW(fit_linearization_power_law(kU, t_l, kTs, options), std::invalid_argument);
}

// The paper's four u >= 0.0727 with t_l errors of 5 % of t_l - t_s, as at 30-50 seeds.
const std::vector<double> kLargeU = {0.0727, 0.145, 0.364, 0.727};

TEST(UlUpperLimit, BoundsAThresholdAtZeroAndNarrowsWithSmallerErrors) {
  std::vector<double> t_l, error, half_error;
  for (double u : kLargeU) {
    t_l.push_back(kTs + kA * std::pow(u, kBeta));
    error.push_back(0.05 * kA * std::pow(u, kBeta));
    half_error.push_back(0.025 * kA * std::pow(u, kBeta));
  }
  const double limit = u_l_upper_limit(kLargeU, t_l, error, kTs);
  EXPECT_GT(limit, 0.0);
  EXPECT_LT(limit, kLargeU.front());
  EXPECT_LT(u_l_upper_limit(kLargeU, t_l, half_error, kTs), limit);
  EXPECT_TRUE(std::isnan(u_l_upper_limit({0.1, 0.2}, {900.0, 1000.0}, {10.0, 10.0}, kTs)));
  EXPECT_TRUE(std::isnan(u_l_upper_limit(kLargeU, t_l, {1.0, 0.0, 1.0, 1.0}, kTs)));
}

TEST(UlUpperLimit, CoversTheTrueThresholdAsOftenAsAOneSigmaLimitShould) {
  // 400 noisy ensembles of a known u_l = 0.02: a one-sided limit at chi^2_min + 1 lies
  // above the true u_l in about 84 % of them (a Gaussian's one-sided 1 sigma); the
  // chi^2/dof scale factor (one degree of freedom here) makes it more conservative (0.92).
  constexpr double kTrueUl = 0.02;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int covered = 0, trials = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<double> t_l, error;
    for (double u : kLargeU) {
      const double rise = kA * std::pow(u - kTrueUl, kBeta);
      t_l.push_back(kTs + rise * std::exp(0.05 * gauss(rng)));
      error.push_back(0.05 * rise);
    }
    const double limit = u_l_upper_limit(kLargeU, t_l, error, kTs);
    ASSERT_TRUE(std::isfinite(limit));
    covered += limit >= kTrueUl ? 1 : 0;
    ++trials;
  }
  const double coverage = static_cast<double>(covered) / trials;
  RecordProperty("coverage", std::to_string(coverage));
  EXPECT_GT(coverage, 0.75);
  EXPECT_LT(coverage, 0.99);
}

TEST(LogLogSlope, RecoversFig5bSlope) {
  // t_l = 900 (1/b_n)^0.14 at b_n = 0.01 .. 0.5.
  const std::vector<double> inverse_b_n = {100.0, 40.0, 26.7, 10.0, 5.0, 2.0};
  std::vector<double> t_l;
  for (double x : inverse_b_n) t_l.push_back(900.0 * std::pow(x, 0.14));
  const LinearFit exact = log_log_slope(inverse_b_n, t_l);
  EXPECT_NEAR(exact.slope, 0.14, 1e-12);
  EXPECT_NEAR(exact.slope_error, 0.0, 1e-12);

  // Residuals +-0.01 in log y alternating: slope error from the residual scatter.
  std::vector<double> noisy = t_l;
  for (std::size_t i = 0; i < noisy.size(); ++i) noisy[i] *= std::exp(i % 2 == 0 ? 0.01 : -0.01);
  const LinearFit fit = log_log_slope(inverse_b_n, noisy);
  EXPECT_NEAR(fit.slope, 0.14, 3.0 * fit.slope_error);
  EXPECT_GT(fit.slope_error, 0.0);
  EXPECT_THROW(log_log_slope({1.0, -1.0}, {1.0, 2.0}), std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
