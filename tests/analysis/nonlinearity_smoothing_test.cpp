#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "analysis/nonlinearity.hpp"

namespace shearflow::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(SmoothInLogTime, ConstantStaysConstantAndWidthZeroIsIdentity) {
  std::vector<double> time, values;
  for (int k = 1; k <= 200; ++k) {
    time.push_back(10.0 * k);
    values.push_back(k % 3 == 0 ? 2.0 : 1.0);
  }
  EXPECT_EQ(smooth_in_log_time(time, values, 0.0), values);
  const std::vector<double> ones(time.size(), 0.7);
  for (double v : smooth_in_log_time(time, ones, 0.2)) EXPECT_NEAR(v, 0.7, 1e-15);
}

TEST(SmoothInLogTime, WindowGrowsWithTime) {
  // At t = 1000 the window +-5 % holds t in [950, 1050]: samples 95..105 of a ramp v = t.
  std::vector<double> time, values;
  for (int k = 1; k <= 200; ++k) {
    time.push_back(10.0 * k);
    values.push_back(10.0 * k);
  }
  const auto smoothed = smooth_in_log_time(time, values, 0.1);
  EXPECT_NEAR(smoothed[99], 1000.0, 1e-9);  // a ramp's centred mean is the ramp
  EXPECT_NEAR(smoothed[0], 10.0, 1e-9);     // early samples: a window of one
}

// Profiles v(y, t) = ref(y) (1 - d(t)) on a linear reference, so that <Delta(t)>_y = d(t).
struct RelaxingProfiles {
  std::vector<double> time;
  std::vector<std::vector<double>> v_x;
};

RelaxingProfiles relaxing_profiles(double tau, double d0) {
  RelaxingProfiles run;
  for (int k = 1; k <= 2000; ++k) {
    const double t = 20.0 * k;
    run.time.push_back(t);
    std::vector<double> profile;
    for (int b = 0; b < 26; ++b)
      profile.push_back((b + 0.5) / 26.0 * (1.0 - d0 * std::exp(-t / tau)));
    run.v_x.push_back(std::move(profile));
  }
  return run;
}

// A relaxing profile with one late noisy profile far from linear: raw, t_l jumps to after
// it; with the profiles smoothed over a 10 % log-time window, t_l stays where Delta crossed.
TEST(LinearizationTime, SmoothingIgnoresALateSingleSpike) {
  RelaxingProfiles run = relaxing_profiles(4000.0, 0.5);
  for (int b = 0; b < 26; ++b) run.v_x[1500][b] *= 0.92;  // t = 30020: Delta = 0.08
  NonlinearityOptions options;
  options.reference_window = TimeWindow{30000.0, 40000.0};
  // Raw: the spike moves the crossing into the reference window: unresolved.
  const NonlinearityCurve raw = degree_of_nonlinearity(run.time, run.v_x, options);
  const auto raw_t_l = linearization_time(raw, 0.05);
  ASSERT_TRUE(raw_t_l.has_value());
  EXPECT_GT(*raw_t_l, 30000.0);
  EXPECT_EQ(linearization_checks(raw_t_l, kNaN, kNaN, raw.reference_window, 0.05),
            std::vector<Unresolved>{Unresolved::ReferenceWindow});
  options.smoothing = 0.1;
  const NonlinearityCurve curve = degree_of_nonlinearity(run.time, run.v_x, options);
  const auto smoothed = linearization_time(curve, 0.05);
  ASSERT_TRUE(smoothed.has_value());
  const double exact = 4000.0 * std::log(0.5 / 0.05);  // 9210
  EXPECT_NEAR(*smoothed, exact, 0.02 * exact);
  EXPECT_TRUE(linearization_checks(smoothed, kNaN, kNaN, curve.reference_window, 0.05).empty());
}

// The paper's small-u profiles "jump above and below the linear profile". A profile 10 %
// above linear at odd samples and 10 % below at even ones: every single profile is 10 %
// off (raw <Delta>_y = 0.1, never below 0.05; the signed mean alternates +-0.1), while
// the log-time running mean averages the excursions away (m samples: |mean| <= 0.1 / m),
// so the smoothed <Delta>_y falls below 0.05 within a few samples and t_l is early.
TEST(Nonlinearity, SmoothingAveragesExcursionsAboveAndBelowTowardLinear) {
  std::vector<double> time;
  std::vector<std::vector<double>> v_x;
  for (int k = 1; k <= 1000; ++k) {
    time.push_back(10.0 * k);
    const double excursion = k % 2 == 1 ? 1.1 : 0.9;
    std::vector<double> profile;
    for (int b = 0; b < 26; ++b) profile.push_back((b + 0.5) / 26.0 * excursion);
    v_x.push_back(std::move(profile));
  }
  NonlinearityOptions options;
  options.smoothing = 0.3;
  const NonlinearityCurve curve = degree_of_nonlinearity(time, v_x, options);
  // The last 250 samples: as many above as below, the reference is the linear profile.
  for (std::size_t k = 0; k < time.size(); ++k) {
    EXPECT_NEAR(curve.delta[k], 0.1, 1e-12) << "t = " << time[k];
    EXPECT_NEAR(curve.signed_delta[k], k % 2 == 0 ? -0.1 : 0.1, 1e-12) << "t = " << time[k];
  }
  EXPECT_FALSE(linearization_time(curve.time, curve.delta).has_value());
  const auto t_l = linearization_time(curve);
  ASSERT_TRUE(t_l.has_value());
  EXPECT_LT(*t_l, 200.0);        // window of >= 3 samples from t = 70 (0.15 t >= 10)
  const std::size_t late = 499;  // t = 5000: the window [4250, 5750] holds 151 samples
  EXPECT_NEAR(curve.smoothed_delta[late], 0.1 / 151.0, 1e-12);
  EXPECT_NEAR(curve.smoothed_signed_delta[late], -0.1 / 151.0, 1e-12);  // 76 above, 75 below
}

// Noise on a linear profile: <Delta>_y has a floor at the mean |noise| / ref. Averaging the
// profiles over the window lowers the floor by about sqrt(samples in the window); a running
// mean of Delta itself does not.
TEST(LinearizationTime, SmoothingTheProfilesLowersTheNoiseFloor) {
  std::mt19937_64 random(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> time;
  std::vector<std::vector<double>> v_x;
  for (int k = 1; k <= 2000; ++k) {
    time.push_back(20.0 * k);
    std::vector<double> profile;
    for (int b = 0; b < 26; ++b) profile.push_back((b + 0.5) / 26.0 * (1.0 + noise(random)));
    v_x.push_back(std::move(profile));
  }
  NonlinearityOptions options;
  options.smoothing = 0.1;  // at t = 20000: 100 samples in the window
  const NonlinearityCurve curve = degree_of_nonlinearity(time, v_x, options);
  const std::size_t late = 999;
  EXPECT_GT(curve.delta[late], 0.15);  // sqrt(2 / pi) 0.3 = 0.24 expected
  EXPECT_GT(smooth_in_log_time(curve.time, curve.delta, 0.1)[late], 0.15);
  EXPECT_LT(curve.smoothed_delta[late], 0.05);  // 0.024 expected
  EXPECT_EQ(curve.smoothed_delta.size(), curve.delta.size());
}

// The floor formula against the measured floor of pure noise: Delta of a linear
// profile plus Gaussian noise of known standard error averages sqrt(2 / pi) sigma / ref.
TEST(NoiseFloor, MatchesTheMeanDeltaOfANoisyLinearProfile) {
  std::mt19937_64 random(11);
  std::vector<double> reference, error;
  for (int b = 0; b < 26; ++b) {
    reference.push_back((b + 0.5) / 26.0);
    error.push_back(0.02);
  }
  const double floor = nonlinearity_noise_floor(reference, error, 1);
  double mean = 0.0;
  const int trials = 4000;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> profile = reference;
    for (int b = 0; b < 26; ++b) profile[b] += std::normal_distribution<double>(0.0, 0.02)(random);
    mean += mean_nonlinearity(profile, reference, 1) / trials;
  }
  EXPECT_NEAR(mean, floor, 0.02 * floor);
  EXPECT_THROW(nonlinearity_noise_floor(reference, {0.1}, 1), std::invalid_argument);
}

// A steady nonlinear profile: against its own late average <Delta>_y is 0; against the
// linear profile it keeps the profile's mean relative deviation from linear.
TEST(Nonlinearity, AFixedLinearReferenceKeepsASteadyNonlinearProfileNonlinear) {
  std::vector<double> time, linear, bent;
  std::vector<std::vector<double>> v_x;
  for (int b = 0; b < 26; ++b) {
    const double y = (b + 0.5) / 26.0;
    linear.push_back(y);
    bent.push_back(y * y);  // |1 - y^2 / y| = 1 - y
  }
  for (int k = 1; k <= 100; ++k) {
    time.push_back(k);
    v_x.push_back(bent);
  }
  NonlinearityOptions options;
  EXPECT_NEAR(degree_of_nonlinearity(time, v_x, options).delta.back(), 0.0, 1e-15);
  options.reference_profile = linear;
  double expected = 0.0;
  for (int b = 1; b < 25; ++b) expected += (1.0 - linear[b]) / 24.0;
  EXPECT_NEAR(degree_of_nonlinearity(time, v_x, options).delta.back(), expected, 1e-12);
  options.reference_profile = std::vector<double>(3, 1.0);
  EXPECT_THROW(degree_of_nonlinearity(time, v_x, options), std::invalid_argument);
}

TEST(SmoothInLogTime, ProfilesOfDifferentLengthsAreRefused) {
  EXPECT_THROW(
      smooth_in_log_time({1.0, 2.0}, std::vector<std::vector<double>>{{1.0, 2.0}, {1.0}}, 0.1),
      std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
