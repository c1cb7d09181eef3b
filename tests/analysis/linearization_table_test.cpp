#include "analysis/linearization_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "synthetic_samples.hpp"

namespace shearflow::analysis {
namespace {

using testing::central_shape_factor;
using testing::relaxing_seed;

constexpr std::size_t kBins = 26;
constexpr double kTs = 470.0, kA = 3000.0, kUl = 0.005, kBeta = 0.48, kD0 = 1.0;

// Seeds whose profiles relax at a rate chosen so that the ensemble's t_l follows Eq. (6)
// with known A, u_l, beta; each seed's relaxation time is scattered by 5% and its v_x
// carries 1% white noise, so the bootstrap over seeds has something to measure.
class LinearizationTableTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937_64 rng(2024);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const double log_ratio = std::log(central_shape_factor(kBins, 1) * kD0 / 0.05);
    for (double u : {0.01, 0.02, 0.05, 0.1, 0.2, 0.4, 0.8}) {
      const double t_l = kTs + kA * std::pow(u - kUl, kBeta);
      const double tau = t_l / log_ratio;
      LinearizationRun run;
      run.u = u;
      for (int s = 0; s < 16; ++s) {
        const double seed_tau = tau * (1.0 + 0.05 * gauss(rng));
        run.seeds.push_back(
            relaxing_seed(u, seed_tau, kD0, kBins, tau / 25.0, 12.0 * tau, 0.01, rng));
      }
      runs.push_back(std::move(run));
      expected_t_l.push_back(t_l);
    }
  }
  std::vector<LinearizationRun> runs;
  std::vector<double> expected_t_l;
};

TEST_F(LinearizationTableTest, BootstrapOverSeedsGivesBetaAndThresholdWithinErrors) {
  LinearizationTableOptions options;
  options.resamples = 100;
  const LinearizationTable table = linearization_table(runs, kTs, options);
  ASSERT_EQ(table.rows.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& row = table.rows[i];
    EXPECT_EQ(row.seeds, 16u);
    ASSERT_TRUE(row.t_l.has_value());
    EXPECT_GT(row.t_l_error, 0.0);
    EXPECT_EQ(row.reached_fraction, 1.0);
    // 5% scatter of 16 seeds' times: t_l within 4 bootstrap errors (plus the small
    // bias of averaging exponentials with scattered rates, ~1%).
    EXPECT_NEAR(*row.t_l, expected_t_l[i], 4.0 * row.t_l_error + 0.01 * expected_t_l[i]);
  }
  ASSERT_TRUE(table.fit.has_value());
  const PowerLawFit& fit = *table.fit;
  EXPECT_EQ(fit.points, runs.size());
  EXPECT_GT(fit.resamples, 95u);
  EXPECT_GT(fit.beta_error, 0.0);
  EXPECT_GT(fit.u_l_error, 0.0);
  EXPECT_NEAR(fit.beta, kBeta, 3.0 * fit.beta_error);
  EXPECT_NEAR(fit.u_l, kUl, 3.0 * fit.u_l_error);
}

TEST_F(LinearizationTableTest, IsDeterministicForAGivenRngSeed) {
  runs.resize(4);
  LinearizationTableOptions options;
  options.resamples = 20;
  const auto a = linearization_table(runs, kTs, options);
  const auto b = linearization_table(runs, kTs, options);
  ASSERT_TRUE(a.fit && b.fit);
  EXPECT_EQ(a.fit->beta_error, b.fit->beta_error);
  EXPECT_EQ(a.rows[2].t_l_error, b.rows[2].t_l_error);
}

TEST_F(LinearizationTableTest, RowsNotReachedAndTooFewRowsGiveNoFit) {
  runs.resize(3);
  runs[1].seeds.clear();
  // Measure the third run against an early, still nonlinear reference: the profile then
  // ends far from it and t_l is not reached.
  runs[2].nonlinearity.reference_window = TimeWindow{0.0, runs[2].seeds[0][20].time};
  LinearizationTableOptions options;
  options.resamples = 5;
  const auto table = linearization_table(runs, kTs, options);
  EXPECT_TRUE(table.rows[0].t_l.has_value());
  EXPECT_FALSE(table.rows[1].t_l.has_value());
  EXPECT_EQ(table.rows[1].seeds, 0u);
  EXPECT_FALSE(table.rows[2].t_l.has_value());
  EXPECT_EQ(table.rows[2].reached_fraction, 0.0);
  EXPECT_FALSE(table.fit.has_value());
}

}  // namespace
}  // namespace shearflow::analysis
