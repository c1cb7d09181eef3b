#include "packing.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "simulation.hpp"
#include "spec.hpp"

namespace shearflow {
namespace {

ExperimentSpec small_spec(double phi, std::uint64_t seed) {
  ExperimentSpec spec;
  spec.phi = phi;
  spec.seed = seed;
  spec.L_y = 20.0;
  spec.aspect = 0.5;
  spec.t_end = 1.0;
  spec.sample_interval = 1.0;
  return spec;
}

TEST(Preparation, ReachesItsForceTolerance) {
  Rng rng(1);
  const PreparedPacking packing = prepare_packing(small_spec(0.9, 1), rng);
  EXPECT_TRUE(packing.quench.converged);
  EXPECT_LT(packing.quench.max_force, kPreparationForceTolerance);
  EXPECT_GT(packing.quench.energy, 0.0);  // phi = 0.90 is above jamming: a jammed solid
}

TEST(Preparation, ReproducesTheRequestedPackingFraction) {
  for (double phi : {0.84, 0.9, 0.95}) {
    Rng rng(2);
    const PreparedPacking packing = prepare_packing(small_spec(phi, 2), rng);
    // Rounding N to whole small-large pairs moves phi by at most half a pair's area
    // (1.16) over the box area (256): 0.0046.
    EXPECT_NEAR(packing.packing_fraction, phi, 0.0046) << "phi " << phi;
  }
}

TEST(Preparation, HalfSmallHalfLargeAndWallsOutsideTheCell) {
  const ExperimentSpec spec = small_spec(0.9, 3);
  Rng rng(spec.seed);
  const ParticleSystem system = prepare_packing(spec, rng).system;
  std::size_t small = 0;
  for (double d : system.diameter) small += d == 1.0;
  EXPECT_EQ(2 * small, system.size());
  EXPECT_FALSE(system.periodic_y);
  for (std::size_t i = 0; i < system.size(); ++i) {
    switch (system.role[i]) {
      case ParticleRole::BottomWall:
        EXPECT_LT(system.y[i], 0.0);
        break;
      case ParticleRole::TopWall:
        EXPECT_GT(system.y[i], spec.L_y);
        break;
      case ParticleRole::Bulk:
        EXPECT_GE(system.y[i], 0.0);
        EXPECT_LE(system.y[i], spec.L_y);
        break;
      case ParticleRole::InnerRing:
      case ParticleRole::OuterRing:
        ADD_FAILURE() << "a Couette ring in the planar cell";
    }
  }
  // Bulk first, then bottom, then top (the wall drive relies on it).
  EXPECT_TRUE(std::is_sorted(system.role.begin(), system.role.end()));
  EXPECT_GT(system.count(ParticleRole::BottomWall), 10u);
  EXPECT_GT(system.count(ParticleRole::TopWall), 10u);
}

TEST(Preparation, TheStandardSystemHasAboutAThousandBulkParticles) {
  EXPECT_NEAR(static_cast<double>(particle_count(0.9, 0.25 * 72.7, 72.7)), 1023.0, 2.0);
}

TEST(Preparation, SameSeedSameBitsOtherSeedOtherPacking) {
  Rng a(5), b(5), c(6);
  const auto first = prepare_packing(small_spec(0.9, 5), a).system;
  const auto second = prepare_packing(small_spec(0.9, 5), b).system;
  const auto other = prepare_packing(small_spec(0.9, 6), c).system;
  EXPECT_EQ(first.x, second.x);
  EXPECT_EQ(first.y, second.y);
  EXPECT_NE(first.x, other.x);
}

}  // namespace
}  // namespace shearflow
