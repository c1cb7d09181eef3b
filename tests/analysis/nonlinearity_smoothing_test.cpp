#include <gtest/gtest.h>

#include <cmath>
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

// A relaxing Delta with one late noisy spike above threshold: raw, t_l jumps to after
// the spike; smoothed over a 10 % log-time window, t_l stays where Delta crossed.
TEST(LinearizationTime, SmoothingIgnoresALateSingleSpike) {
  NonlinearityCurve curve;
  for (int k = 1; k <= 2000; ++k) {
    const double t = 20.0 * k;
    curve.time.push_back(t);
    curve.delta.push_back(0.5 * std::exp(-t / 4000.0) + 0.01);
  }
  curve.delta[1500] = 0.08;  // t = 30020
  curve.reference_window = {30000.0, 40000.0};
  // Raw: the spike sits inside the reference window, so t_l counts as not reached.
  EXPECT_FALSE(linearization_time(curve, 0.05).has_value());
  const auto smoothed = linearization_time(curve, 0.05, 0.1);
  ASSERT_TRUE(smoothed.has_value());
  const double exact = 4000.0 * std::log(0.5 / 0.04);  // 10103
  EXPECT_NEAR(*smoothed, exact, 0.02 * exact);
}

}  // namespace
}  // namespace shearflow::analysis
