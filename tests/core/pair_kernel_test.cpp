#include "pair_kernel.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "force_compute.hpp"
#include "neighbor_list.hpp"
#include "test_systems.hpp"

namespace shearflow {
namespace {

// The SIMD kernels the build and this CPU can run.
std::vector<PairKernel> simd_kernels() {
  std::vector<PairKernel> kernels;
  for (PairKernel kernel : {PairKernel::Avx2, PairKernel::Avx512}) {
    if (ForceCompute::available(kernel)) kernels.push_back(kernel);
  }
  return kernels;
}

// Random disks with random velocities, jiggled after the build so that the list
// holds touching and untouching pairs, inside the box and across both edges; with
// walls (bottom and top slabs, y not periodic) when `walled`.
ParticleSystem random_state(std::size_t n, double phi, std::uint64_t seed, bool walled) {
  ParticleSystem system = testing::random_disks(n, phi, seed);
  Rng rng(seed + 1000);
  for (std::size_t i = 0; i < n; ++i) {
    system.vx[i] = rng.uniform() - 0.5;
    system.vy[i] = rng.uniform() - 0.5;
  }
  if (walled) {
    system.periodic_y = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (system.y[i] < 2.0) system.role[i] = ParticleRole::BottomWall;
      if (system.y[i] > system.box_y - 2.0) system.role[i] = ParticleRole::TopWall;
    }
  }
  return system;
}

void jiggle(ParticleSystem& system, Rng& rng) {
  for (std::size_t i = 0; i < system.size(); ++i) {
    system.x[i] += 0.1 * (rng.uniform() - 0.5);
    system.y[i] += 0.1 * (rng.uniform() - 0.5);
  }
}

// The README's claim: every SIMD kernel gives the scalar loop's forces and sums to
// the bit (tolerance zero), on random configurations of every pair count modulo 8.
TEST(PairKernel, SimdForcesAndSumsEqualTheScalarLoopToTheBit) {
  if (simd_kernels().empty()) GTEST_SKIP() << "no SIMD kernel on this CPU";
  int compared = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    for (const bool walled : {false, true}) {
      ParticleSystem system = random_state(300 + 7 * seed, 0.80 + 0.01 * seed, seed, walled);
      NeighborList list;
      list.build(system);
      Rng rng(seed);
      jiggle(system, rng);
      ParticleSystem scalar = system;
      const ForceCompute reference(0.0375 * seed, PairKernel::Scalar);
      const PairObservables expected = reference.compute_observed(scalar, list);
      ASSERT_GT(expected.bulk_contacts, 0u);
      for (PairKernel kernel : simd_kernels()) {
        const ForceCompute wide(0.0375 * seed, kernel);
        for (const bool observe : {false, true}) {
          ParticleSystem simd = system;
          PairObservables got = expected;
          if (observe) {
            got = wide.compute_observed(simd, list);
          } else {
            wide.compute(simd, list);
          }
          EXPECT_EQ(simd.fx, scalar.fx) << to_string(kernel) << " seed " << seed;
          EXPECT_EQ(simd.fy, scalar.fy) << to_string(kernel) << " seed " << seed;
          EXPECT_EQ(got.virial_xy_conservative, expected.virial_xy_conservative);
          EXPECT_EQ(got.virial_xy_damping, expected.virial_xy_damping);
          EXPECT_EQ(got.potential_energy, expected.potential_energy);
          EXPECT_EQ(got.bulk_contacts, expected.bulk_contacts);
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 0);
}

TEST(PairKernel, TheBestKernelIsAvailableAndAnUnavailableOneIsRefused) {
  EXPECT_TRUE(ForceCompute::available(ForceCompute::best_kernel()));
  EXPECT_TRUE(ForceCompute::available(PairKernel::Scalar));
  for (PairKernel kernel : {PairKernel::Avx2, PairKernel::Avx512}) {
    if (!ForceCompute::available(kernel)) {
      EXPECT_THROW(ForceCompute(0.0375, kernel), std::invalid_argument);
    }
  }
}

}  // namespace
}  // namespace shearflow
