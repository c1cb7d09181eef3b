#include "analysis/ensemble.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace shearflow::analysis {
namespace {

Sample make_sample(std::uint64_t index, double time, double v0, double v1, double stress) {
  Sample s;
  s.index = index;
  s.time = time;
  s.v_x = {v0, v1};
  s.v_y = {0.0, 0.0};
  s.dvy2 = {v0 * v0, v1 * v1};
  s.phi = {0.9, 0.8};
  s.shear_stress = stress;
  s.strain = 0.1 * static_cast<double>(index);
  return s;
}

class EnsembleAverage : public ::testing::Test {
 protected:
  void SetUp() override {
    // Three seeds; the third has only reached sample 0 so far.
    seeds = {
        {make_sample(0, 10.0, 1.0, 2.0, 1.0), make_sample(1, 20.0, 1.0, 4.0, 3.0)},
        {make_sample(0, 10.0, 2.0, 4.0, 2.0), make_sample(1, 20.0, 3.0, 6.0, 5.0)},
        {make_sample(0, 10.0, 3.0, 6.0, 3.0)},
    };
  }
  std::vector<std::vector<Sample>> seeds;
};

TEST_F(EnsembleAverage, AveragesEachIndexOverTheSeedsThatHaveIt) {
  const auto ensemble = ensemble_average(seeds);
  ASSERT_EQ(ensemble.size(), 2u);

  EXPECT_EQ(ensemble[0].seeds, 3u);
  EXPECT_EQ(ensemble[0].time, 10.0);
  EXPECT_NEAR(ensemble[0].v_x.mean[0], 2.0, 1e-14);
  EXPECT_NEAR(ensemble[0].v_x.mean[1], 4.0, 1e-14);
  // values 1, 2, 3: sample sd 1, se 1 / sqrt(3).
  EXPECT_NEAR(ensemble[0].v_x.standard_error[0], 1.0 / std::sqrt(3.0), 1e-14);
  EXPECT_NEAR(ensemble[0].v_x.standard_error[1], 2.0 / std::sqrt(3.0), 1e-14);
  EXPECT_EQ(ensemble[0].v_x.count, 3u);
  EXPECT_NEAR(ensemble[0].dvy2.mean[0], 14.0 / 3.0, 1e-14);
  EXPECT_NEAR(ensemble[0].shear_stress.mean, 2.0, 1e-14);
  EXPECT_EQ(ensemble[0].shear_stress.count, 3u);

  EXPECT_EQ(ensemble[1].seeds, 2u);
  EXPECT_NEAR(ensemble[1].v_x.mean[0], 2.0, 1e-14);
  EXPECT_NEAR(ensemble[1].v_x.mean[1], 5.0, 1e-14);
  // values 1, 3: sd sqrt(2), se 1.
  EXPECT_NEAR(ensemble[1].v_x.standard_error[0], 1.0, 1e-14);
  EXPECT_NEAR(ensemble[1].shear_stress.mean, 4.0, 1e-14);
  EXPECT_NEAR(ensemble[1].scalar(ScalarQuantity::Strain).mean, 0.1, 1e-14);
  EXPECT_NEAR(ensemble[1].profile(ProfileQuantity::PackingFraction).mean[1], 0.8, 1e-14);
}

TEST_F(EnsembleAverage, ScalarSeriesFeedsTheTimeAverage) {
  const auto ensemble = ensemble_average(seeds);
  const auto stress = scalar_series(ensemble, ScalarQuantity::ShearStress);
  ASSERT_EQ(stress.size(), 2u);
  EXPECT_NEAR(stress[1], 4.0, 1e-14);
  const Estimate mean = time_average(times_of(ensemble), stress, {0.0, 20.0});
  EXPECT_NEAR(mean.mean, 3.0, 1e-14);  // (2 + 4) / 2
  EXPECT_EQ(mean.count, 2u);
  EXPECT_EQ(scalar_series(seeds[0], ScalarQuantity::ShearStress), (std::vector<double>{1.0, 3.0}));
  EXPECT_EQ(times_of(seeds[0]), (std::vector<double>{10.0, 20.0}));
}

TEST_F(EnsembleAverage, SingleSeedHasNaNStandardError) {
  const auto ensemble = ensemble_average({seeds[2]});
  ASSERT_EQ(ensemble.size(), 1u);
  EXPECT_TRUE(std::isnan(ensemble[0].v_x.standard_error[0]));
}

TEST_F(EnsembleAverage, MatchesByIndexNotByPositionAndCountsDuplicatesOnce) {
  seeds[0] = {seeds[0][1], seeds[0][0], seeds[0][0]};  // out of order and repeated
  const auto ensemble = ensemble_average(seeds);
  EXPECT_EQ(ensemble[0].seeds, 3u);
  EXPECT_NEAR(ensemble[0].v_x.mean[0], 2.0, 1e-14);
  EXPECT_NEAR(ensemble[1].v_x.mean[1], 5.0, 1e-14);
}

TEST_F(EnsembleAverage, RejectsProfilesOfDifferentBinCounts) {
  seeds[1][0].v_x.push_back(1.0);
  EXPECT_THROW(ensemble_average(seeds), std::invalid_argument);
}

TEST_F(EnsembleAverage, TimeAveragesOverAWindow) {
  const auto ensemble = ensemble_average(seeds);
  const ProfileEstimate over_ensemble =
      time_average_profile(ensemble, ProfileQuantity::VelocityX, {0.0, 20.0});
  EXPECT_NEAR(over_ensemble.mean[1], (4.0 + 5.0) / 2.0, 1e-14);
  EXPECT_EQ(over_ensemble.count, 2u);

  // Per seed first: seed means of bin 1 are 3, 5, 6 -> 14/3, se = sd(3,5,6)/sqrt(3).
  const ProfileEstimate over_seeds =
      time_average_profile(seeds, ProfileQuantity::VelocityX, {0.0, 20.0});
  EXPECT_NEAR(over_seeds.mean[1], 14.0 / 3.0, 1e-14);
  const double sd = std::sqrt(((3 - 14.0 / 3) * (3 - 14.0 / 3) + (5 - 14.0 / 3) * (5 - 14.0 / 3) +
                               (6 - 14.0 / 3) * (6 - 14.0 / 3)) /
                              2.0);
  EXPECT_NEAR(over_seeds.standard_error[1], sd / std::sqrt(3.0), 1e-14);
  EXPECT_EQ(over_seeds.count, 3u);

  // Only sample 1 in the window: seeds 0 and 1 have it, stresses 3 and 5.
  const Estimate stress = time_average_scalar(seeds, ScalarQuantity::ShearStress, {15.0, 25.0});
  EXPECT_NEAR(stress.mean, 4.0, 1e-14);
  EXPECT_NEAR(stress.standard_error, 1.0, 1e-14);
  EXPECT_EQ(stress.count, 2u);

  EXPECT_THROW(time_average_profile(ensemble, ProfileQuantity::VelocityX, {30.0, 40.0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
