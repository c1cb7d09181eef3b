#include "analysis/temperature_difference.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace shearflow::analysis {
namespace {

// <dv_y^2>(y) = T0 + g b over 26 bins: with 1 bin excluded and 2 averaged at each wall,
// the hot-top difference is g ((24 + 23) - (1 + 2)) / 2 = 22 g.
ProfileEstimate linear_profile(double T0, double g, double error) {
  ProfileEstimate p;
  for (int b = 0; b < 26; ++b) {
    p.mean.push_back(T0 + g * b);
    p.standard_error.push_back(error);
  }
  p.count = 50;
  return p;
}

TEST(TemperatureDifference, KnownLinearProfile) {
  const ProfileEstimate p = linear_profile(1e-4, 2e-5, 1e-6);
  const Estimate top = temperature_difference(p, Wall::Top);
  EXPECT_NEAR(top.mean, 22.0 * 2e-5, 1e-15);
  // Four bins of error s each, divided by 2: s.
  EXPECT_NEAR(top.standard_error, 1e-6, 1e-18);
  EXPECT_EQ(top.count, 50u);
  EXPECT_NEAR(temperature_difference(p.mean, Wall::Bottom), -22.0 * 2e-5, 1e-15);
}

TEST(TemperatureDifference, ConfigurableBins) {
  const ProfileEstimate p = linear_profile(0.0, 1.0, 0.0);
  TemperatureDifferenceOptions options;
  options.excluded_bins = 0;
  options.bins_per_side = 1;
  EXPECT_NEAR(temperature_difference(p.mean, Wall::Top, options), 25.0, 1e-12);
  options.bins_per_side = 14;
  EXPECT_THROW(temperature_difference(p.mean, Wall::Top, options), std::invalid_argument);
}

TEST(TemperatureDifference, HotWallIsTheVibratedOneElseTheShearingTop) {
  EXPECT_EQ(hot_wall(VibratedWall::Bottom), Wall::Bottom);
  EXPECT_EQ(hot_wall(VibratedWall::Top), Wall::Top);
  EXPECT_EQ(hot_wall(VibratedWall::None), Wall::Top);
}

TEST(TemperatureDifference, WithoutErrorsTheErrorIsNaN) {
  ProfileEstimate p = linear_profile(0.0, 1.0, 0.0);
  p.standard_error.clear();
  EXPECT_TRUE(std::isnan(temperature_difference(p, Wall::Top).standard_error));
}

TEST(TemperatureDifference, HotWallBinJoinsOnlyTheHotGroup) {
  // T = b over 26 bins, hot top: hot group {25, 24, 23} -> 24, cold {1, 2} -> 1.5.
  const ProfileEstimate p = linear_profile(0.0, 1.0, 1.0);
  TemperatureDifferenceOptions options;
  options.include_hot_wall_bin = true;
  const Estimate top = temperature_difference(p, Wall::Top, options);
  EXPECT_NEAR(top.mean, 24.0 - 1.5, 1e-12);
  // Errors 1 per bin: sqrt(3 / 9 + 2 / 4).
  EXPECT_NEAR(top.standard_error, std::sqrt(1.0 / 3.0 + 0.5), 1e-12);
  // Hot bottom: hot {0, 1, 2} -> 1, cold {24, 23} -> 23.5.
  EXPECT_NEAR(temperature_difference(p.mean, Wall::Bottom, options), 1.0 - 23.5, 1e-12);
}

TEST(TemperatureThreshold, BracketsBetweenLargestLinearAndSmallestNonlinear) {
  const TemperatureThreshold t = temperature_threshold(
      {{2e-4, false}, {3e-3, true}, {8e-4, false}, {1.5e-3, true}, {std::nan(""), true}});
  ASSERT_TRUE(t.largest_linear && t.smallest_nonlinear);
  EXPECT_NEAR(*t.largest_linear, 8e-4, 1e-18);
  EXPECT_NEAR(*t.smallest_nonlinear, 1.5e-3, 1e-18);
  EXPECT_TRUE(t.consistent);
}

TEST(TemperatureThreshold, OverlappingShapesAreInconsistentAndOneSideMayBeEmpty) {
  EXPECT_FALSE(temperature_threshold({{2e-3, false}, {1e-3, true}}).consistent);
  const TemperatureThreshold only_linear = temperature_threshold({{2e-3, false}});
  EXPECT_TRUE(only_linear.consistent);
  EXPECT_FALSE(only_linear.smallest_nonlinear.has_value());
}

}  // namespace
}  // namespace shearflow::analysis
