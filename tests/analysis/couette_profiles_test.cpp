#include "analysis/couette_profiles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace shearflow::analysis {
namespace {

constexpr double kRingSpeed = 0.01 * 20.0;  // Omega R_1

// Bin centres 0.5, 1.5, ..., 29.5 small diameters from the inner ring.
std::vector<double> distances() {
  std::vector<double> x;
  for (int b = 0; b < 30; ++b) x.push_back(b + 0.5);
  return x;
}

// A seed whose v_theta is ring_speed exp(-x / xi) and dv_theta2 = temperature at every
// sample in [20, 80] rotations, and ten times that (and a flat v_theta) outside it.
std::vector<CouetteProfileSample> seed_samples(double xi, double temperature) {
  std::vector<CouetteProfileSample> samples;
  for (int k = 0; k <= 100; ++k) {
    CouetteProfileSample s;
    s.rotations = k;
    const bool inside = k >= 20 && k <= 80;
    for (double x : distances()) {
      s.v_theta.push_back(inside ? kRingSpeed * std::exp(-x / xi) : kRingSpeed);
      s.dv_theta2.push_back(inside ? temperature : 10.0 * temperature);
      s.phi.push_back(0.845);
    }
    samples.push_back(s);
  }
  return samples;
}

TEST(CouetteProfiles, AverageTheWindowOverSeedsWithTheirScatter) {
  const std::vector<std::vector<CouetteProfileSample>> seeds = {
      seed_samples(2.5, 1e-5), seed_samples(3.0, 2e-5), seed_samples(3.5, 3e-5)};
  const CouetteWindowProfiles p =
      couette_window_profiles(seeds, {20.0, 80.0}, distances(), kRingSpeed);
  EXPECT_EQ(p.seeds, 3u);
  ASSERT_EQ(p.v_theta_over_ring.mean.size(), 30u);
  // Bin 0 (x = 0.5): the mean of exp(-0.5 / xi) over the three seeds.
  const double e[] = {std::exp(-0.5 / 2.5), std::exp(-0.5 / 3.0), std::exp(-0.5 / 3.5)};
  EXPECT_NEAR(p.v_theta_over_ring.mean[0], (e[0] + e[1] + e[2]) / 3.0, 1e-12);
  EXPECT_NEAR(p.dv_theta2.mean[7], 2e-5, 1e-17);
  // Between seeds: standard deviation 1e-5 over sqrt(3).
  EXPECT_NEAR(p.dv_theta2.standard_error[7], 1e-5 / std::sqrt(3.0), 1e-17);
  EXPECT_NEAR(p.phi.mean[29], 0.845, 1e-12);
  // Each seed's decay length is its xi exactly (an exponential is a line in the log).
  EXPECT_EQ(p.decay_length.count, 3u);
  EXPECT_NEAR(p.decay_length.mean, 3.0, 1e-9);
  EXPECT_NEAR(p.decay_length.standard_error, 0.5 / std::sqrt(3.0), 1e-9);
  // The tenth of the ring speed lies near xi ln 10 (linear between bin centres: within
  // 2 % of it for bins 1 diameter wide and xi >= 2.5).
  EXPECT_EQ(p.band_width.count, 3u);
  EXPECT_NEAR(p.band_width.mean, 3.0 * std::log(10.0), 0.02 * 3.0 * std::log(10.0));
}

TEST(CouetteProfiles, BandWidthInterpolatesBetweenBinCentres) {
  // 1, 0.6, 0.2, 0.0: 0.15 is passed a quarter of the way from x = 2.5 to x = 3.5.
  EXPECT_NEAR(band_width({0.5, 1.5, 2.5, 3.5}, {1.0, 0.6, 0.2, 0.0}, 0.15), 2.75, 1e-12);
  EXPECT_TRUE(std::isnan(band_width({0.5, 1.5}, {1.0, 0.6}, 0.1)));
  EXPECT_NEAR(band_width({0.5, 1.5}, {0.05, 0.0}, 0.1), 0.5, 1e-12);
}

TEST(CouetteProfiles, WindowThatNoSeedReachesIsEmpty) {
  const CouetteWindowProfiles p =
      couette_window_profiles({seed_samples(3.0, 1e-5)}, {200.0, 300.0}, distances(), kRingSpeed);
  EXPECT_EQ(p.seeds, 0u);
  EXPECT_TRUE(p.v_theta_over_ring.mean.empty());
  EXPECT_EQ(p.band_width.count, 0u);
}

TEST(CouetteProfiles, OneSeedHasNoError) {
  const CouetteWindowProfiles p =
      couette_window_profiles({seed_samples(3.0, 1e-5)}, {60.0, 80.0}, distances(), kRingSpeed);
  EXPECT_EQ(p.seeds, 1u);
  EXPECT_TRUE(std::isnan(p.v_theta_over_ring.standard_error[0]));
  EXPECT_NEAR(p.decay_length.mean, 3.0, 1e-9);
}

TEST(CouetteProfiles, RefusesProfilesOfAnotherLengthAndBadOptions) {
  auto samples = seed_samples(3.0, 1e-5);
  samples[30].dv_theta2.pop_back();
  EXPECT_THROW(couette_window_profiles({samples}, {20.0, 80.0}, distances(), kRingSpeed),
               std::invalid_argument);
  EXPECT_THROW(couette_window_profiles({}, {80.0, 20.0}, distances(), kRingSpeed),
               std::invalid_argument);
  EXPECT_THROW(couette_window_profiles({}, {20.0, 80.0}, distances(), 0.0), std::invalid_argument);
  EXPECT_THROW(couette_window_profiles({}, {20.0, 80.0}, distances(), kRingSpeed, {1.5, 0.01}),
               std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
