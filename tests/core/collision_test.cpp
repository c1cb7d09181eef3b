#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "spec.hpp"
#include "test_systems.hpp"

namespace shearflow {
namespace {

// Coefficient of restitution of a head-on collision of two unit masses, measured with
// the engine's integrator at the default time step.
// `onset` in [0, 1) moves the start by that share of the gap closed in one step, so that
// the contact begins at that point of a step.
double measured_restitution(double d1, double d2, double b_n, double dt, double onset = 0.0) {
  const double s = 0.5 * (d1 + d2);
  const double v0 = 0.05;
  const double gap = 0.2 + onset * 2 * v0 * dt;
  ParticleSystem system = testing::two_disks(d1, d2, 10.0, 10.0, 10.0 + s + gap, 10.0);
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

// The restitution of one collision depends on where in a step the contact begins and
// ends (an O(dt v) error that changes sign with the onset); averaged over the onset, as
// the many collisions of a flow are, the share of the normal kinetic energy that a
// collision dissipates, 1 - e^2, stays within 1 % of the damped oscillator's at every
// dt up to kMaxDt and over the paper's damping (Fig. 5b: e = 0.99 ... 0.1 for
// small-small pairs), although a single collision strays from e by up to 0.007 at dt =
// 0.1 and the strongest damping comes out low in e itself (0.085 for 0.100 at dt = 0.1,
// 0.094 at 0.04: an energy loss of 0.9928 for 0.9900). At the paper's e = 0.92 the mean
// e stays within 0.001 of the oscillator's.
TEST(BinaryCollision, EnergyLossAveragedOverTheContactsOnsetHoldsUpToTheLargestDt) {
  const double diameters[3][2] = {{1.0, 1.0}, {1.0, 1.4}, {1.4, 1.4}};
  constexpr int kOnsets = 32;
  for (double b_n : {0.00452, kDefaultDamping, 0.836}) {
    for (const auto& pair : diameters) {
      const double analytic = analytic_restitution(pair[0], pair[1], b_n);
      for (double dt : {0.01, 0.04, 0.05, 0.08, kMaxDt}) {
        double sum = 0.0, sum_squares = 0.0, lowest = 1.0, highest = 0.0;
        for (int k = 0; k < kOnsets; ++k) {
          const double e = measured_restitution(pair[0], pair[1], b_n, dt, (k + 0.5) / kOnsets);
          sum += e;
          sum_squares += e * e;
          lowest = std::min(lowest, e);
          highest = std::max(highest, e);
        }
        const double average = sum / kOnsets;
        const double loss = 1.0 - sum_squares / kOnsets;
        const double analytic_loss = 1.0 - analytic * analytic;
        std::printf(
            "restitution b_n = %g d = %.1f/%.1f dt = %.3f: mean over onsets %.5f "
            "(analytic %.5f), range %.5f-%.5f, energy loss %.5f (analytic %.5f)\n",
            b_n, pair[0], pair[1], dt, average, analytic, lowest, highest, loss, analytic_loss);
        EXPECT_NEAR(loss, analytic_loss, 0.01 * analytic_loss)
            << "b_n " << b_n << " diameters " << pair[0] << ", " << pair[1] << " dt " << dt;
        if (b_n == kDefaultDamping) {
          EXPECT_NEAR(average, analytic, 0.001)
              << "diameters " << pair[0] << ", " << pair[1] << " dt " << dt;
        }
      }
    }
  }
}

}  // namespace
}  // namespace shearflow
