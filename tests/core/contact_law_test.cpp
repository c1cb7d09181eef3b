#include "contact_law.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "force_compute.hpp"
#include "neighbor_list.hpp"
#include "test_systems.hpp"

namespace shearflow {
namespace {

using testing::two_disks;

// Eq. (1): F = (1 - r/s)/s along the line of centres, V = (1/2)(1 - r/s)^2.
TEST(ContactLaw, TwoDisksForceAndEnergyMatchTheFormula) {
  for (const auto& [d1, d2] : {std::pair{1.0, 1.0}, {1.0, 1.4}, {1.4, 1.4}}) {
    const double s = 0.5 * (d1 + d2);
    const double r = 0.93 * s;
    ParticleSystem system = two_disks(d1, d2, 10.0, 10.0, 10.0 + r * 0.6, 10.0 + r * 0.8);
    NeighborList list;
    list.build(system);
    const ForceCompute forces(0.0);
    forces.compute(system, list);
    const double magnitude = (1.0 - r / s) / s;
    EXPECT_NEAR(system.fx[1], magnitude * 0.6, 1e-14);
    EXPECT_NEAR(system.fy[1], magnitude * 0.8, 1e-14);
    EXPECT_NEAR(forces.potential_energy(system, list), 0.5 * (1 - r / s) * (1 - r / s), 1e-15);
  }
}

TEST(ContactLaw, ForcesAreEqualAndOpposite) {
  ParticleSystem system = two_disks(1.0, 1.4, 5.0, 5.0, 5.9, 5.5);
  system.vx = {0.3, -0.1};
  system.vy = {0.05, 0.2};
  NeighborList list;
  list.build(system);
  ForceCompute(0.0375).compute(system, list);
  EXPECT_NE(system.fx[0], 0.0);
  EXPECT_DOUBLE_EQ(system.fx[0], -system.fx[1]);
  EXPECT_DOUBLE_EQ(system.fy[0], -system.fy[1]);
}

TEST(ContactLaw, NoForceWithoutOverlap) {
  ParticleSystem system = two_disks(1.0, 1.0, 5.0, 5.0, 6.0001, 5.0);
  NeighborList list;
  list.build(system);
  ForceCompute(0.0375).compute(system, list);
  EXPECT_EQ(system.fx[0], 0.0);
  EXPECT_EQ(system.fy[1], 0.0);
}

// F = -grad V, checked by central differences of the energy (step 1e-6, tolerance 1e-8).
TEST(ContactLaw, ForceIsMinusTheGradientOfTheEnergy) {
  ParticleSystem system = two_disks(1.0, 1.4, 5.0, 5.0, 5.7, 5.6);
  NeighborList list;
  list.build(system);
  const ForceCompute forces(0.0);
  forces.compute(system, list);
  const double h = 1e-6;
  for (double* coordinate : {&system.x[0], &system.y[0]}) {
    const double saved = *coordinate;
    *coordinate = saved + h;
    const double up = forces.potential_energy(system, list);
    *coordinate = saved - h;
    const double down = forces.potential_energy(system, list);
    *coordinate = saved;
    const double force = coordinate == &system.x[0] ? system.fx[0] : system.fy[0];
    EXPECT_NEAR(force, -(up - down) / (2 * h), 1e-8);
  }
}

// Eq. (2): the damping force is -b_n (v_ij . n) n.
TEST(ContactLaw, DampingOpposesTheNormalRelativeVelocity) {
  ParticleSystem system = two_disks(1.0, 1.0, 5.0, 5.0, 5.99, 5.0);
  system.vx = {0.5, 0.0};
  system.vy = {0.7, 0.0};  // tangential part must not be damped
  NeighborList list;
  list.build(system);
  ForceCompute(0.1).compute(system, list);
  // n points from j to i: (-1, 0); v_ij . n = -0.5; spring (1 - 0.99) pushes i to -x.
  EXPECT_NEAR(system.fx[0], -0.01 + 0.1 * -0.5 * 1.0, 1e-14);
  EXPECT_NEAR(system.fy[0], 0.0, 1e-15);
}

TEST(ContactLaw, FindsPairAcrossPeriodicBoundary) {
  ParticleSystem system = two_disks(1.0, 1.0, 0.2, 5.0, 39.5, 5.0);  // r = 0.7 across x
  NeighborList list;
  list.build(system);
  ForceCompute(0.0).compute(system, list);
  EXPECT_NEAR(system.fx[0], (1.0 - 0.7) * 1.0, 1e-12);  // pushed towards +x, away from j
  EXPECT_NEAR(system.fx[1], -(1.0 - 0.7), 1e-12);
  // The same after a rebuild with one disk wrapped past the edge.
  system.x[0] = -0.1;  // moves out of the box; the rebuild wraps it to 39.9
  system.x[1] = 39.5;
  list.build(system);
  ForceCompute(0.0).compute(system, list);
  EXPECT_NEAR(system.x[0], 39.9, 1e-12);
  EXPECT_NEAR(system.fx[0], 1.0 - 0.4, 1e-12);  // still pushed away from j, now at 39.5
}

}  // namespace
}  // namespace shearflow
