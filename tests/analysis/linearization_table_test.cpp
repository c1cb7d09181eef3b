#include "analysis/linearization_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "synthetic_samples.hpp"

namespace shearflow::analysis {
namespace {

using testing::central_shape_factor;
using testing::relaxing_seed;

constexpr std::size_t kBins = 26, kGroups = 10;
constexpr double kTs = 470.0, kA = 3000.0, kUl = 0.005, kBeta = 0.48, kD0 = 1.0;

// The v_x sums of seeds kept per group (seed mod kGroups), as the server's projection
// keeps them.
GroupedProfileSeries grouped(const std::vector<std::vector<Sample>>& seeds) {
  std::vector<GroupedProfileSums> rows(seeds.front().size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    rows[k].index = static_cast<std::int64_t>(k);
    rows[k].time = seeds.front()[k].time;
    rows[k].counts.assign(kGroups, 0.0);
    rows[k].sums.assign(kGroups * kBins, 0.0);
  }
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    const std::size_t g = s % kGroups;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      rows[k].counts[g] += 1.0;
      for (std::size_t b = 0; b < kBins; ++b) rows[k].sums[g * kBins + b] += seeds[s][k].v_x[b];
    }
  }
  return GroupedProfileSeries(std::move(rows));
}

// Seeds whose profiles relax at a rate chosen so that the ensemble's t_l follows Eq. (6)
// with known A, u_l, beta; each seed's relaxation time is scattered by `tau_scatter` and
// its v_x carries white noise of relative size `noise`.
struct Eq6Points {
  std::vector<double> u, expected_t_l, interval;
  std::vector<GroupedProfileSeries> v_x;
};

Eq6Points eq6_points(double tau_scatter, double noise, std::size_t seeds) {
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double log_ratio = std::log(central_shape_factor(kBins, 1) * kD0 / 0.05);
  Eq6Points points;
  for (double u : {0.01, 0.02, 0.05, 0.1, 0.2, 0.4, 0.8}) {
    const double t_l = kTs + kA * std::pow(u - kUl, kBeta);
    const double tau = t_l / log_ratio;
    std::vector<std::vector<Sample>> runs;
    for (std::size_t s = 0; s < seeds; ++s) {
      const double seed_tau = tau * (1.0 + tau_scatter * gauss(rng));
      runs.push_back(relaxing_seed(u, seed_tau, kD0, kBins, tau / 25.0, 12.0 * tau, noise, rng));
    }
    points.u.push_back(u);
    points.expected_t_l.push_back(t_l);
    points.interval.push_back(tau / 25.0);
    points.v_x.push_back(grouped(runs));
  }
  return points;
}

TEST(LinearizationEstimate, IdenticalGroupsGiveTheKnownTlWithZeroError) {
  const Eq6Points points = eq6_points(0.0, 0.0, kGroups);
  for (std::size_t i = 0; i < points.u.size(); ++i) {
    const auto row = linearization_estimate(points.v_x[i], {}, points.u[i], points.interval[i]);
    EXPECT_EQ(row.seeds, 10);
    ASSERT_TRUE(row.t_l.has_value());
    // Linear interpolation between samples tau / 25 apart: within one sample interval.
    EXPECT_NEAR(*row.t_l, points.expected_t_l[i], points.interval[i]);
    EXPECT_NEAR(row.t_l_error, 0.0, 1e-9 * points.expected_t_l[i]);
    EXPECT_EQ(row.reached_fraction, 1.0);
    EXPECT_EQ(row.replicates.size(), kGroups);
    EXPECT_TRUE(row.resolved());
  }
}

TEST(LinearizationEstimate, JackknifeOverGroupsGivesBetaAndThresholdWithinErrors) {
  const Eq6Points points = eq6_points(0.05, 0.01, 20);
  std::vector<LinearizationEstimate> rows;
  for (std::size_t i = 0; i < points.u.size(); ++i) {
    rows.push_back(linearization_estimate(points.v_x[i], {}, points.u[i], points.interval[i]));
    const auto& row = rows.back();
    ASSERT_TRUE(row.t_l.has_value());
    EXPECT_GT(row.t_l_error, 0.0);
    // 5% scatter of 20 seeds' times: t_l within 4 jackknife errors (plus the small bias
    // of averaging exponentials with scattered rates, ~1%).
    EXPECT_NEAR(*row.t_l, points.expected_t_l[i],
                4.0 * row.t_l_error + 0.01 * points.expected_t_l[i]);
  }
  const auto fit = fit_with_jackknife(points.u, rows, kTs);
  ASSERT_TRUE(fit.has_value());
  EXPECT_EQ(fit->points, points.u.size());
  EXPECT_EQ(fit->resamples, kGroups);
  EXPECT_GT(fit->beta_error, 0.0);
  EXPECT_GT(fit->u_l_error, 0.0);
  EXPECT_NEAR(fit->beta, kBeta, 3.0 * fit->beta_error);
  EXPECT_NEAR(fit->u_l, kUl, 3.0 * fit->u_l_error);
}

TEST(LinearizationEstimate, UnreachedRowsAndTooFewRowsGiveNoFit) {
  const Eq6Points points = eq6_points(0.0, 0.0, kGroups);
  LinearizationOptions early;
  // Against a reference that still holds the initial shape the profile ends far from it.
  early.nonlinearity.reference_window = TimeWindow{0.0, 2.0 * points.interval[0]};
  std::vector<LinearizationEstimate> rows = {
      linearization_estimate(points.v_x[0], {}, points.u[0], points.interval[0]),
      linearization_estimate(points.v_x[1], early, points.u[1], points.interval[1]),
      linearization_estimate(points.v_x[2], {}, points.u[2], points.interval[2])};
  EXPECT_FALSE(rows[1].t_l.has_value());
  EXPECT_EQ(rows[1].reached_fraction, 0.0);
  EXPECT_FALSE(fit_with_jackknife({points.u[0], points.u[1], points.u[2]}, rows, kTs).has_value());
}

TEST(SteadyShape, ParabolicProfileIsNonlinearAndLinearOneIsNot) {
  ProfileEstimate linear, curved;
  for (std::size_t b = 0; b < kBins; ++b) {
    const double eta = testing::bin_centre(b, kBins);
    linear.mean.push_back(0.1 * eta);
    curved.mean.push_back(0.1 * eta * (1.0 - 0.5 * (1.0 - eta * eta)));
    linear.standard_error.push_back(1e-6);
    curved.standard_error.push_back(1e-6);
  }
  const SteadyShape flat = steady_shape(linear, 0.1, 0.05, 1);
  EXPECT_NEAR(flat.nonlinearity, 0.0, 1e-12);
  EXPECT_EQ(flat.nonlinear, false);
  const SteadyShape bent = steady_shape(curved, 0.1, 0.05, 1);
  EXPECT_NEAR(bent.nonlinearity, 0.5 * central_shape_factor(kBins, 1), 1e-12);
  EXPECT_EQ(bent.nonlinear, true);
  EXPECT_FALSE(steady_shape(curved, 0.0, 0.05, 1).nonlinear.has_value());  // u = 0
}

}  // namespace
}  // namespace shearflow::analysis
