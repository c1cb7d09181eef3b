#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "simulation.hpp"

namespace shearflow {
namespace {

// The paper's check of Eq. (4): on average, the bulk virial shear stress and the
// shear stress |F_x|/L_x on each wall agree within a few percent in steady shear.
TEST(SlowSteadyShear, WallStressAndBulkVirialStressAgree) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 3;
  spec.u = 0.2;
  spec.L_y = 30.0;
  spec.aspect = 0.5;
  spec.t_end = 4000.0;
  spec.sample_interval = 20.0;
  Simulation simulation(spec);
  double bulk = 0.0, top = 0.0, bottom = 0.0;
  int count = 0;
  simulation.advance(UINT64_MAX, [&](const Sample& sample) {
    if (sample.time <= 1000.0) return;  // past the transient (t_s ~ 2 L_y / 0.3 = 200)
    bulk += sample.shear_stress;
    top += sample.wall_stress_top;
    bottom += sample.wall_stress_bottom;
    ++count;
  });
  ASSERT_GT(count, 100);
  bulk /= count;
  top /= count;
  bottom /= count;
  // The bulk resists the top wall (F_x < 0 on it) and drags the bottom one along.
  EXPECT_LT(top, 0.0);
  EXPECT_GT(bottom, 0.0);
  EXPECT_GT(bulk, 0.0);
  EXPECT_NEAR(std::abs(top) / bulk, 1.0, 0.05) << "bulk " << bulk << " top wall " << top;
  EXPECT_NEAR(std::abs(bottom) / bulk, 1.0, 0.05) << "bulk " << bulk << " bottom wall " << bottom;
}

// Stress mode above the yield stress: the top wall flows, and once its velocity is
// steady the bulk's force on it balances the applied force, <F_x>/L_x = -stress.
TEST(SlowSteadyShear, FlowingWallBalancesTheAppliedStress) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 4;
  spec.mode = DriveMode::Stress;
  spec.stress = 5e-3;
  spec.L_y = 20.0;
  spec.aspect = 0.5;
  spec.t_end = 3000.0;
  spec.sample_interval = 20.0;
  Simulation simulation(spec);
  double wall = 0.0, first_strain = 0.0, last_strain = 0.0;
  int count = 0;
  simulation.advance(UINT64_MAX, [&](const Sample& s) {
    if (s.time <= 1000.0) return;
    if (count == 0) first_strain = s.strain;
    last_strain = s.strain;
    wall += s.wall_stress_top;
    ++count;
  });
  EXPECT_GT(last_strain - first_strain, 1.0) << "the wall should keep flowing";
  EXPECT_NEAR(wall / count, -spec.stress, 0.05 * spec.stress);
}

}  // namespace
}  // namespace shearflow
