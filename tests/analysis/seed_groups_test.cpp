#include "analysis/seed_groups.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace shearflow::analysis {
namespace {

TEST(SeedSums, GiveMeanAndStandardErrorOfTheValues) {
  // 1, 2, 3: mean 2, sample variance 1, standard error sqrt(1 / 3).
  EXPECT_DOUBLE_EQ(mean_from_sums(6.0, 3.0), 2.0);
  EXPECT_NEAR(standard_error_from_sums(6.0, 14.0, 3.0), std::sqrt(1.0 / 3.0), 1e-15);
  EXPECT_TRUE(std::isnan(mean_from_sums(0.0, 0.0)));
  EXPECT_TRUE(std::isnan(standard_error_from_sums(1.0, 1.0, 1.0)));
}

// Two bins, three groups: group 0 holds two seeds with profiles (1, 2) and (3, 4), group 1
// one seed (5, 6), group 2 none; the second row lacks group 1.
GroupedProfileSeries two_rows() {
  GroupedProfileSums first{0, 10.0, {2.0, 1.0, 0.0}, {4.0, 6.0, 5.0, 6.0, 0.0, 0.0}};
  GroupedProfileSums second{1, 20.0, {2.0, 0.0, 0.0}, {2.0, 2.0, 0.0, 0.0, 0.0, 0.0}};
  return GroupedProfileSeries({first, second});
}

TEST(GroupedProfileSeries, MeansOverAllGroupsOrAllButOne) {
  const GroupedProfileSeries v_x = two_rows();
  EXPECT_EQ(v_x.bins(), 2u);
  EXPECT_EQ(v_x.seeds(), 3);
  EXPECT_EQ(v_x.groups(), (std::set<std::size_t>{0, 1}));
  const ProfileSeries all = v_x.series();
  ASSERT_EQ(all.time, (std::vector<double>{10.0, 20.0}));
  EXPECT_EQ(all.mean[0], (std::vector<double>{3.0, 4.0}));
  EXPECT_EQ(all.mean[1], (std::vector<double>{1.0, 1.0}));
  const ProfileSeries without_0 = v_x.series(0);  // only group 1's seed, only in row 0
  ASSERT_EQ(without_0.time, (std::vector<double>{10.0}));
  EXPECT_EQ(without_0.mean[0], (std::vector<double>{5.0, 6.0}));
  EXPECT_EQ(v_x.series(1).mean[0], (std::vector<double>{2.0, 3.0}));
}

TEST(GroupedProfileSeries, RejectsRowsOfUnequalSize) {
  GroupedProfileSums first{0, 1.0, {1.0, 0.0}, {1.0, 1.0, 0.0, 0.0}};
  GroupedProfileSums second{1, 2.0, {1.0, 0.0}, {1.0, 0.0}};
  EXPECT_THROW(GroupedProfileSeries({first, second}), std::runtime_error);
}

TEST(WindowMean, AveragesTheSamplesInTheLogTimeWindowOrTakesTheNearest) {
  const ProfileSeries series{{90.0, 100.0, 110.0, 200.0}, {{1.0}, {2.0}, {3.0}, {10.0}}};
  EXPECT_EQ(window_mean(series, 100.0, 0.2), std::vector<double>{2.0});  // 90 .. 110
  EXPECT_EQ(window_mean(series, 100.0, 0.0), std::vector<double>{2.0});
  EXPECT_EQ(window_mean(series, 170.0, 0.01), std::vector<double>{10.0});  // nearest: 200
  EXPECT_TRUE(window_mean({}, 1.0, 0.1).empty());
}

TEST(LinearProfile, IsUTimesTheBinCentres) {
  EXPECT_EQ(bin_centres(4), (std::vector<double>{0.125, 0.375, 0.625, 0.875}));
  EXPECT_EQ(linear_profile(2.0, 2), (std::vector<double>{0.5, 1.5}));
}

}  // namespace
}  // namespace shearflow::analysis
