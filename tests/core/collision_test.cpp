#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "spec.hpp"
#include "test_systems.hpp"

namespace shearflow {
namespace {

// Coefficient of restitution of a head-on collision of two unit masses, measured with
// the engine's integrator at the default time step.
double measured_restitution(double d1, double d2, double b_n, double dt) {
  const double s = 0.5 * (d1 + d2);
  const double v0 = 0.05;
  ParticleSystem system = testing::two_disks(d1, d2, 10.0, 10.0, 10.0 + s + 0.2, 10.0);
  system.vx = {v0, -v0};
  NeighborList list;
  const ForceCompute forces(b_n);
  const VelocityVerlet integrator(dt);
  list.build(system);
  forces.compute(system, list);
  testing::run_steps(system, list, forces, integrator, static_cast<int>(40.0 / dt));
  return -(system.vx[0] - system.vx[1]) / (2 * v0);
}

// Damped oscillator of reduced mass 1/2 and stiffness 1/s^2:
// e = exp(-gamma pi / omega_d), gamma = b_n / (2 mu), omega_d^2 = k/mu - gamma^2.
double analytic_restitution(double d1, double d2, double b_n) {
  const double s = 0.5 * (d1 + d2);
  const double mu = 0.5;
  const double gamma = b_n / (2 * mu);
  const double omega_d = std::sqrt(1.0 / (s * s * mu) - gamma * gamma);
  return std::exp(-gamma * M_PI / omega_d);
}

const double kDefaultDt = ExperimentSpec{}.dt;
const double kDefaultDamping = ExperimentSpec{}.b_n;

TEST(BinaryCollision, SmallSmallRestitutionIsThePapers092) {
  EXPECT_NEAR(measured_restitution(1.0, 1.0, kDefaultDamping, kDefaultDt), 0.92, 0.005);
}

TEST(BinaryCollision, MixedPairMatchesTheDampedOscillator) {
  EXPECT_NEAR(measured_restitution(1.0, 1.4, kDefaultDamping, kDefaultDt),
              analytic_restitution(1.0, 1.4, kDefaultDamping), 0.005);
}

TEST(BinaryCollision, LargeLargeMatchesTheDampedOscillator) {
  EXPECT_NEAR(measured_restitution(1.4, 1.4, kDefaultDamping, kDefaultDt),
              analytic_restitution(1.4, 1.4, kDefaultDamping), 0.005);
}

TEST(BinaryCollision, StrongDampingStillMatches) {
  // e = 0.1 end of the paper's range (b_n ~ 0.8 for small-small).
  const double b_n = 0.8;
  EXPECT_NEAR(measured_restitution(1.0, 1.0, b_n, kDefaultDt), analytic_restitution(1.0, 1.0, b_n),
              0.005);
}

TEST(BinaryCollision, UndampedCollisionIsElastic) {
  // Only the discrete contact onset and release (O(dt v)) differ from e = 1.
  EXPECT_NEAR(measured_restitution(1.0, 1.4, 0.0, kDefaultDt), 1.0, 1e-4);
}

// The timestep study (docs/REPRODUCTION.md, "Time step"): at every dt of the study the
// restitution of each pair type stays within 0.005 of the damped oscillator's, and
// within 0.002 of the smallest dt's, so dt up to 0.05 leaves the binary collision as
// the paper's model has it. A small-small collision lasts pi / omega_d = 2.22.
TEST(BinaryCollision, RestitutionOfEveryPairTypeHoldsAcrossTheTimestepStudy) {
  const double diameters[3][2] = {{1.0, 1.0}, {1.0, 1.4}, {1.4, 1.4}};
  for (const auto& pair : diameters) {
    const double reference = measured_restitution(pair[0], pair[1], kDefaultDamping, 0.005);
    for (double dt : {0.005, 0.01, 0.02, 0.04, 0.05}) {
      const double e = measured_restitution(pair[0], pair[1], kDefaultDamping, dt);
      EXPECT_NEAR(e, analytic_restitution(pair[0], pair[1], kDefaultDamping), 0.005)
          << "diameters " << pair[0] << ", " << pair[1] << " dt " << dt;
      EXPECT_NEAR(e, reference, 0.002)
          << "diameters " << pair[0] << ", " << pair[1] << " dt " << dt;
      std::printf("restitution d = %.1f/%.1f dt = %.3f: e = %.5f (analytic %.5f)\n", pair[0],
                  pair[1], dt, e, analytic_restitution(pair[0], pair[1], kDefaultDamping));
    }
  }
}

}  // namespace
}  // namespace shearflow
