#include <gtest/gtest.h>

#include <cmath>

#include "packing.hpp"
#include "test_systems.hpp"

namespace shearflow {
namespace {

class UndampedPeriodicBox : public ::testing::Test {
 protected:
  void SetUp() override {
    system_ = testing::random_disks(400, 0.88, 7);
    minimize_fire(system_, 1e-10, 1'000'000);
    Rng rng(11);
    for (std::size_t i = 0; i < system_.size(); ++i) {
      system_.vx[i] = 0.1 * (rng.uniform() - 0.5);
      system_.vy[i] = 0.1 * (rng.uniform() - 0.5);
    }
    list_.build(system_);
    forces_.compute(system_, list_);
  }
  ParticleSystem system_;
  NeighborList list_;
  const ForceCompute forces_{0.0};
  const VelocityVerlet integrator_{ExperimentSpec{}.dt};
};

// Velocity Verlet is symplectic: over 2e5 steps the total energy only oscillates
// (relative drift below 1e-4 of the kinetic energy scale).
TEST_F(UndampedPeriodicBox, EnergyDriftIsBounded) {
  const double start = testing::total_energy(system_, list_, forces_);
  double worst = 0.0;
  for (int block = 0; block < 20; ++block) {
    testing::run_steps(system_, list_, forces_, integrator_, 10'000);
    worst = std::max(worst, std::abs(testing::total_energy(system_, list_, forces_) - start));
  }
  EXPECT_LT(worst / start, 1e-4) << "start energy " << start;
  EXPECT_GT(list_.builds(), 1u);  // the particles moved enough to rebuild the list
}

TEST_F(UndampedPeriodicBox, TotalMomentumIsConserved) {
  auto momentum = [&] {
    double px = 0, py = 0;
    for (std::size_t i = 0; i < system_.size(); ++i) {
      px += system_.vx[i];
      py += system_.vy[i];
    }
    return std::pair{px, py};
  };
  const auto [px0, py0] = momentum();
  testing::run_steps(system_, list_, forces_, integrator_, 50'000);
  const auto [px1, py1] = momentum();
  EXPECT_NEAR(px1, px0, 1e-11);
  EXPECT_NEAR(py1, py0, 1e-11);
}

TEST(DampedPeriodicBox, MomentumIsConservedWithDampingToo) {
  ParticleSystem system = testing::random_disks(300, 0.9, 3);
  Rng rng(5);
  for (std::size_t i = 0; i < system.size(); ++i) {
    system.vx[i] = rng.uniform() - 0.5;
    system.vy[i] = rng.uniform() - 0.5;
  }
  double px0 = 0;
  for (double v : system.vx) px0 += v;
  NeighborList list;
  const ForceCompute forces(0.0375);
  list.build(system);
  forces.compute(system, list);
  testing::run_steps(system, list, forces, VelocityVerlet(0.01), 20'000);
  double px1 = 0;
  for (double v : system.vx) px1 += v;
  EXPECT_NEAR(px1, px0, 1e-10);
}

}  // namespace
}  // namespace shearflow
