#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "simulation.hpp"

namespace shearflow {
namespace {

// Steady wall and virial stress of one run, with the standard error of their time
// averages from block means (blocks of 500 time units, longer than the stress's
// correlation time in steady shear).
struct SteadyStress {
  double wall = 0.0, wall_error = 0.0, virial = 0.0, virial_error = 0.0;
};

SteadyStress steady_stress(double dt) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 5;
  spec.u = 0.364;
  spec.L_y = 30.0;
  spec.aspect = 0.5;
  spec.dt = dt;
  spec.t_end = 6000.0;
  spec.sample_interval = 20.0;
  Simulation simulation(spec);
  constexpr double kSteadyFrom = 1000.0, kBlock = 500.0;
  std::vector<double> wall_blocks, virial_blocks;
  double wall = 0.0, virial = 0.0;
  int in_block = 0;
  simulation.advance(UINT64_MAX, [&](const Sample& sample) {
    if (sample.time <= kSteadyFrom) return;
    wall += 0.5 * (std::abs(sample.wall_stress_top) + std::abs(sample.wall_stress_bottom));
    virial += sample.shear_stress;
    if (++in_block == static_cast<int>(kBlock / spec.sample_interval)) {
      wall_blocks.push_back(wall / in_block);
      virial_blocks.push_back(virial / in_block);
      wall = virial = 0.0;
      in_block = 0;
    }
  });
  const auto mean_and_error = [](const std::vector<double>& blocks, double& mean, double& error) {
    mean = 0.0;
    for (double b : blocks) mean += b;
    mean /= blocks.size();
    double squares = 0.0;
    for (double b : blocks) squares += (b - mean) * (b - mean);
    error = std::sqrt(squares / (blocks.size() - 1) / blocks.size());
  };
  SteadyStress result;
  mean_and_error(wall_blocks, result.wall, result.wall_error);
  mean_and_error(virial_blocks, result.virial, result.virial_error);
  return result;
}

// The timestep studies' stress comparison (README, "The time step"): every sweep file
// runs at dt = 0.1 (at 0.04 until 2026-12-22); the steady stress at either agrees with
// dt = 0.005's within 3 combined errors.
TEST(SlowTimestep, SteadyStressAtTheChosenDtAgreesWithTheSmallestDt) {
  const SteadyStress fine = steady_stress(0.005);
  for (double dt : {0.04, 0.1}) {
    const SteadyStress chosen = steady_stress(dt);
    EXPECT_NEAR(chosen.wall, fine.wall, 3.0 * std::hypot(chosen.wall_error, fine.wall_error))
        << "wall stress at dt " << dt << " " << chosen.wall << " +- " << chosen.wall_error
        << ", at 0.005 " << fine.wall << " +- " << fine.wall_error;
    EXPECT_NEAR(chosen.virial, fine.virial,
                3.0 * std::hypot(chosen.virial_error, fine.virial_error))
        << "virial stress at dt " << dt << " " << chosen.virial << " +- " << chosen.virial_error
        << ", at 0.005 " << fine.virial << " +- " << fine.virial_error;
  }
}

}  // namespace
}  // namespace shearflow
