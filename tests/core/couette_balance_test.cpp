#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "simulation.hpp"

namespace shearflow {
namespace {

// Angular momentum balance of the Couette cell: the bulk's angular momentum L obeys
// dL/dt = -(torque_inner + torque_outer) (the rings' torques are those from the bulk),
// and L stays bounded in steady state, so over rotations 2-8 the mean torques on the two
// rings cancel: |<torque_inner + torque_outer>| below 5% of |<torque_inner>|. (The
// bound on L gives at most 2 L_max / T, L_max = N v_ring R_2 ~ 2e3 here, against a
// drag torque of order 10 over T ~ 1900; the tolerance is that bound with room for
// fluctuations.) About 1200 disks for 60000 steps, a few CPU-seconds.
TEST(SlowCouetteBalance, TorquesOnTheTwoRingsCancelOnAverageInSteadyState) {
  ExperimentSpec spec;
  spec.geometry = Geometry::Couette;
  spec.phi = 0.845;
  spec.seed = 3;
  spec.R_1 = 5.0;
  spec.R_2 = 20.0;
  spec.Omega = 0.02;  // ring speed 0.1, as at the paper's point with R_1 = 10
  spec.dt = 0.04;
  const double rotation = 2.0 * M_PI / spec.Omega;
  spec.t_end = 8.0 * rotation;
  spec.sample_interval = 10.0;
  spec.bin_height = 2.5;
  Simulation simulation(spec);
  double inner = 0.0, outer = 0.0;
  std::size_t count = 0;
  simulation.advance(UINT64_MAX, [&](const Sample& sample) {
    if (sample.rotations < 2.0) return;
    inner += sample.torque_inner;
    outer += sample.torque_outer;
    ++count;
  });
  ASSERT_GT(count, 100u);
  inner /= count;
  outer /= count;
  EXPECT_LT(inner, 0.0);  // the bulk holds the inner ring back
  EXPECT_GT(outer, 0.0);  // and drags the outer ring along
  EXPECT_LT(std::abs(inner + outer), 0.05 * std::abs(inner))
      << "inner " << inner << ", outer " << outer;
}

}  // namespace
}  // namespace shearflow
