#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "analysis/nonlinearity.hpp"

namespace shearflow::analysis {
namespace {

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
    for (int b = 0; b < 26; ++b) profile.push_back((b + 0.5) / 26.0 * (1.0 - d0 * std::exp(-t / tau)));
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
  // Raw: the spike sits inside the reference window, so t_l counts as not reached.
  EXPECT_FALSE(linearization_time(degree_of_nonlinearity(run.time, run.v_x, options), 0.05));
  options.smoothing = 0.1;
  const auto smoothed = linearization_time(degree_of_nonlinearity(run.time, run.v_x, options), 0.05);
  ASSERT_TRUE(smoothed.has_value());
  const double exact = 4000.0 * std::log(0.5 / 0.05);  // 9210
  EXPECT_NEAR(*smoothed, exact, 0.02 * exact);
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
  EXPECT_THROW(smooth_in_log_time({1.0, 2.0}, std::vector<std::vector<double>>{{1.0, 2.0}, {1.0}}, 0.1),
               std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
