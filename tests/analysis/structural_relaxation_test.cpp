#include "analysis/structural_relaxation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "analysis/glass_table.hpp"
#include "analysis/vogel_fulcher_fit.hpp"
#include "rng.hpp"

namespace shearflow::analysis {
namespace {

double gaussian(Rng& rng) {
  const double u = 1.0 - rng.uniform(), v = rng.uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
}

// Density modes of `vectors` wave vectors, each an independent complex Ornstein-Uhlenbeck
// process: C(t) = exp(-t / tau) exactly in the mean.
std::vector<std::vector<double>> relaxing_modes(std::size_t samples, std::size_t vectors,
                                                double lag_time, double tau, std::uint64_t seed) {
  Rng rng(seed);
  const double a = std::exp(-lag_time / tau), kick = std::sqrt(1.0 - a * a);
  std::vector<double> current(2 * vectors);
  for (double& value : current) value = gaussian(rng);
  std::vector<std::vector<double>> series;
  for (std::size_t s = 0; s < samples; ++s) {
    series.push_back(current);
    for (double& value : current) value = a * value + kick * gaussian(rng);
  }
  return series;
}

TEST(StructureFactorPeak, FindsAGaussianPeakBetweenBins) {
  std::vector<double> s(100);
  for (std::size_t b = 0; b < s.size(); ++b) {
    const double k = (b + 0.5) * 0.1;
    s[b] = k < 1.0 ? 0.0 : 1.0 + 2.0 * std::exp(-(k - 5.33) * (k - 5.33) / (2.0 * 0.3 * 0.3));
  }
  const StructurePeak peak = structure_factor_peak(s, 0.1, 3.0, 8.0);
  // The parabola through three bins of a Gaussian of width 0.3 lands within 0.005.
  EXPECT_NEAR(peak.k_0, 5.33, 0.005);
  EXPECT_NEAR(peak.height, 3.0, 0.01);
  EXPECT_THROW(structure_factor_peak(s, 0.1, 20.0, 30.0), std::invalid_argument);
}

TEST(CollectiveCorrelation, RotatingModesGiveTheCosine) {
  // rho_k(t) = exp(-i w t) for three vectors: C(t) = cos(w t), so C = 1/e at acos(1/e)/w.
  const double w = 0.05, dt = 0.5;
  std::vector<std::vector<double>> modes;
  for (int s = 0; s < 400; ++s) {
    std::vector<double> m;
    for (int v = 0; v < 3; ++v) {
      m.push_back(std::cos(w * s * dt));
      m.push_back(-std::sin(w * s * dt));
    }
    modes.push_back(m);
  }
  const auto blocks = collective_correlation_blocks(modes, 4, 100);
  const std::vector<double> c = pooled_correlation(blocks);
  ASSERT_EQ(c.size(), 101u);
  for (std::size_t lag = 0; lag < c.size(); ++lag)
    EXPECT_NEAR(c[lag], std::cos(w * lag * dt), 1e-12);
  const RelaxationTime tau = relaxation_time(blocks, dt);
  // Linear interpolation of the cosine over dt = 0.5 errs by less than 1e-3.
  EXPECT_NEAR(tau.tau, std::acos(std::exp(-1.0)) / w, 1e-3 * tau.tau);
  EXPECT_NEAR(tau.tau_error, 0.0, 1e-9);  // every block alike
}

TEST(CollectiveCorrelation, RecoversTheRelaxationTimeOfAnExponential) {
  const double tau_true = 20.0, dt = 1.0;
  const auto modes = relaxing_modes(4000, 40, dt, tau_true, 7);
  const RelaxationTime tau = relaxation_time(collective_correlation_blocks(modes, 8, 100), dt);
  // 4000 samples of 40 modes hold about 8000 independent tau-long stretches: tau within
  // 5 %, and the jackknife error agrees with the deviation within 4 of itself.
  EXPECT_NEAR(tau.tau, tau_true, 0.05 * tau_true);
  EXPECT_GT(tau.tau_error, 0.0);
  EXPECT_LT(std::fabs(tau.tau - tau_true), 4.0 * tau.tau_error);
  EXPECT_EQ(tau.blocks, 8u);
}

TEST(CrossingTime, InterpolatesLinearlyAndIsNaNWithoutACrossing) {
  EXPECT_NEAR(crossing_time({1.0, 0.5, 0.2}, 2.0, 0.35), 2.0 + 2.0 * 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(crossing_time({1.0, 0.9, 0.8}, 1.0, std::exp(-1.0))));
}

TEST(SelfCorrelation, PoolsOriginsLagByLag) {
  const std::vector<CorrelationBlock> blocks = {self_correlation_block({1, 2, 3}, {0.8, 0.5, 0.3}),
                                                self_correlation_block({1, 2}, {0.6, 0.3})};
  const std::vector<double> c = pooled_correlation(blocks);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_TRUE(std::isnan(c[0]));  // no origin sampled at lag 0
  EXPECT_NEAR(c[1], 0.7, 1e-12);
  EXPECT_NEAR(c[2], 0.4, 1e-12);
  EXPECT_NEAR(c[3], 0.3, 1e-12);
}

// tau(T) of known Vogel-Fulcher parameters at eight temperatures.
struct VogelFulcherData {
  std::vector<double> T, tau, error;
};
VogelFulcherData vogel_fulcher_data(double noise, std::uint64_t seed) {
  Rng rng(seed);
  VogelFulcherData data;
  for (double T = 0.006; T < 0.0205; T += 0.002) {
    const double tau = 2.0 * std::exp(0.05 / (T - 0.004));
    data.T.push_back(T);
    data.tau.push_back(tau * std::exp(noise * gaussian(rng)));
    data.error.push_back(0.05 * tau);
  }
  return data;
}

TEST(VogelFulcherFit, RecoversExactParameters) {
  const VogelFulcherData data = vogel_fulcher_data(0.0, 1);
  const VogelFulcherFit fit = fit_vogel_fulcher(data.T, data.tau, data.error);
  EXPECT_NEAR(fit.tau_0, 2.0, 1e-6);
  EXPECT_NEAR(fit.A, 0.05, 1e-8);
  EXPECT_NEAR(fit.T_0, 0.004, 1e-9);
  EXPECT_NEAR(fit.chi_square, 0.0, 1e-12);
  EXPECT_EQ(fit.points, 8u);
  EXPECT_NEAR(vogel_fulcher_tau(fit, 0.01), 2.0 * std::exp(0.05 / 0.006), 1e-6);
  EXPECT_TRUE(std::isinf(vogel_fulcher_tau(fit, 0.004)));
  // The inverse: tau = 2 e^10 at T = 0.004 + 0.05 / 10.
  const FitTemperature at = vogel_fulcher_temperature(fit, 2.0 * std::exp(10.0));
  EXPECT_NEAR(at.T, 0.009, 1e-9);
  EXPECT_TRUE(std::isnan(vogel_fulcher_temperature(fit, 1.0).T));  // below tau_0
}

TEST(VogelFulcherFit, ErrorsCoverTheTruthUnderFivePercentNoise) {
  // Twenty noisy data sets: T_0 within 3 of its error in every one, and the errors'
  // scale right (the mean squared z of T_0 between 0.2 and 3).
  double z2 = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const VogelFulcherData data = vogel_fulcher_data(0.05, seed);
    const VogelFulcherFit fit = fit_vogel_fulcher(data.T, data.tau, data.error);
    ASSERT_GT(fit.T_0_error, 0.0);
    const double z = (fit.T_0 - 0.004) / fit.T_0_error;
    EXPECT_LT(std::fabs(z), 3.0) << "seed " << seed;
    EXPECT_LT(std::fabs(fit.A - 0.05), 3.5 * fit.A_error) << "seed " << seed;
    // The temperature where tau = 100 tau(0.02) of the truth, within 3.5 of its error (the
    // linearised covariance of a fit nonlinear in T_0; two of twenty lie near 3.1).
    const double tau_100 = 100.0 * 2.0 * std::exp(0.05 / 0.016);
    const FitTemperature at = vogel_fulcher_temperature(fit, tau_100);
    EXPECT_LT(std::fabs(at.T - (0.004 + 0.05 / std::log(tau_100 / 2.0))), 3.5 * at.T_error)
        << "seed " << seed;
    z2 += z * z / 20.0;
  }
  EXPECT_GT(z2, 0.2);
  EXPECT_LT(z2, 3.0);
}

TEST(VogelFulcherFit, RefusesTooFewOrNonPositivePoints) {
  EXPECT_THROW(fit_vogel_fulcher({0.01, 0.02, 0.03}, {5, 3, 2}, {1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(fit_vogel_fulcher({0.01, 0.02, 0.03, 0.04}, {5, 3, -2, 1}, {1, 1, 1, 1}),
               std::invalid_argument);
  EXPECT_THROW(fit_vogel_fulcher({0.01, 0.02}, {5, 3, 2}, {1, 1, 1}), std::invalid_argument);
}

// Two seeds at two temperatures: density modes relaxing with tau = 8 and 30, an S(k)
// peaked at 5.4, and a self part exp(-lag / tau_s) sampled from two origins.
TEST(GlassTable, RowsCarryTauAndThePeakPerTemperature) {
  const double dt = 1.0;
  std::vector<GlassRun> runs;
  for (std::int64_t seed = 1; seed <= 2; ++seed) {
    GlassRun run;
    run.seed = seed;
    double time = 0.0;
    for (const auto& [T, tau] : {std::pair{0.02, 8.0}, std::pair{0.01, 30.0}}) {
      const auto modes = relaxing_modes(3000, 30, dt, tau, 10 * seed + (T > 0.015 ? 1 : 2));
      for (std::size_t s = 0; s < modes.size(); ++s) {
        time += dt;
        GlassSample g;
        g.temperature = T;
        g.measured = s >= 100;  // the first 100 samples equilibrate
        g.k_0 = 5.4;
        g.density_modes = modes[s];
        g.structure_factor.assign(100, 0.0);
        for (std::size_t b = 30; b < 100; ++b) {
          const double k = (b + 0.5) * 0.1;
          g.structure_factor[b] = 1.0 + 2.0 * std::exp(-(k - 5.4) * (k - 5.4) / 0.18);
        }
        for (double origin : {100.0, 1000.0}) {
          if (s + 1 > origin) {
            const double lag = (static_cast<double>(s) + 1.0 - origin) * dt;
            g.self_lags.push_back(lag);
            g.self_intermediate.push_back(std::exp(-lag / (2.0 * tau)));
            g.self_intermediate_plain.push_back(std::exp(-lag / tau));
          }
        }
        run.time.push_back(time);
        run.glass.push_back(std::move(g));
      }
    }
    runs.push_back(std::move(run));
  }
  const std::vector<GlassTemperatureRow> rows = glass_relaxation_table(runs, dt, 100.0);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].T, 0.02);  // by decreasing T
  EXPECT_EQ(rows[1].T, 0.01);
  for (const auto& row : rows) {
    const double tau = row.T > 0.015 ? 8.0 : 30.0;
    EXPECT_EQ(row.seeds, 2u);
    EXPECT_EQ(row.samples, 2u * 2900u);
    EXPECT_NEAR(row.k_0, 5.4, 0.005);
    // 2 x 2900 samples of 30 modes: within 8 %; the exact self parts within a sample.
    EXPECT_NEAR(row.tau, tau, 0.08 * tau);
    EXPECT_GT(row.tau_error, 0.0);
    EXPECT_NEAR(row.tau_self, 2.0 * tau, 0.05 * tau);
    EXPECT_NEAR(row.tau_self_plain, tau, 0.05 * tau);
    EXPECT_EQ(row.equilibrated, 100.0 >= kEquilibrationMultiple * row.tau_self);
  }
  // Two temperatures cannot carry a three-parameter fit.
  const VogelFulcherFit fit = fit_glass_table(rows);
  EXPECT_EQ(fit.points, 1u);  // T = 0.01 (tau_self 60) is not equilibrated in 100
  EXPECT_TRUE(std::isnan(fit.T_0));
}

}  // namespace
}  // namespace shearflow::analysis
