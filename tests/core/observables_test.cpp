#include "observables.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace shearflow {
namespace {

// A cell whose bulk is `particles` disks in one bin (bin 3), observed every 0.2 time
// units with v_y = a omega cos(omega t) (the wall's in-phase motion, the same in every
// particle) plus an independent Gaussian part of variance s^2.
class VibratedBin : public ::testing::Test {
 protected:
  static constexpr int kParticles = 40;
  static constexpr int kBin = 3;

  ExperimentSpec spec(double omega) const {
    ExperimentSpec s;
    s.L_y = 16.0;
    s.aspect = 0.6;
    s.omega = omega;
    s.vibrated_wall = omega > 0.0 ? VibratedWall::Top : VibratedWall::None;
    return s;
  }

  // The sample after `observations` observations of the synthetic velocities.
  Sample observe(const ExperimentSpec& s, double a, double sigma, int observations,
                 double drift = 0.0) {
    ParticleSystem system;
    system.resize(kParticles);
    system.box_x = s.L_x();
    system.periodic_y = false;
    const double bin_height = s.L_y / s.bin_count();
    for (int i = 0; i < kParticles; ++i) {
      system.x[i] = system.box_x * i / kParticles;
      system.y[i] = (kBin + 0.5) * bin_height;
      system.diameter[i] = 1.0;
      system.role[i] = ParticleRole::Bulk;
    }
    SampleAccumulator accumulator(s, kParticles);
    SampleSums sums;
    sums.reset(accumulator.bins(), accumulator.phase_bins());
    std::mt19937_64 rng(7);
    std::normal_distribution<double> gauss(0.0, sigma);
    for (int k = 1; k <= observations; ++k) {
      const double t = 0.2 * k;
      for (int i = 0; i < kParticles; ++i) {
        system.vy[i] = a * s.omega * std::cos(s.omega * t) + drift * t + gauss(rng);
      }
      accumulator.add(sums, system, PairObservables{}, 0.0, 0.0, t);
    }
    return accumulator.finish(sums, 0, 1, 0.2 * observations, 0.0);
  }
};

TEST_F(VibratedBin, PhaseResolvedTemperatureLeavesOutTheCoherentOscillation) {
  // omega = 0.8, A = 0.2: V = a omega = 0.16, V^2 / 2 = 0.0128 against s^2 = 1e-3, over
  // 785 observations (20 periods): n = 31400 values.
  const double a = 0.2, omega = 0.8, s2 = 1e-3;
  const int observations = 785;
  const Sample sample = observe(spec(omega), a, std::sqrt(s2), observations);
  const double n = static_cast<double>(kParticles) * observations;
  // Statistical error of a variance of n Gaussian values: s^2 sqrt(2 / n) = 8e-6; take
  // 4 of them (the within-phase-bin lines leave V^2 / 2 * 3e-5 = 4e-7 and a bias of at
  // most 2 * 16 / n = 1e-3 relative).
  const double tolerance = 4.0 * s2 * std::sqrt(2.0 / n);
  EXPECT_NEAR(sample.dvy2_phase[kBin], s2, tolerance);
  // The old definition counts the oscillation: s^2 + V^2 / 2, to within the mean of
  // cos^2 over a window of 19.99 periods (1 / (4 pi 20) relative) and its scatter.
  const double coherent = 0.5 * a * a * omega * omega;
  EXPECT_NEAR(sample.dvy2[kBin], s2 + coherent, 0.01 * coherent);
  // Bins without particles stay at 0 in both.
  EXPECT_EQ(sample.dvy2_phase[0], 0.0);
  EXPECT_EQ(sample.dvy2[0], 0.0);
}

TEST_F(VibratedBin, SlowVibrationIsLeftOutAsWellInShortWindows) {
  // omega = 0.1 (period 63) over one 20-unit sample window: the old definition counts a
  // part of V^2 / 2 that depends on where the window falls; the new one does not.
  const double a = 0.2, omega = 0.1, s2 = 1e-4;
  const int observations = 100;
  const Sample sample = observe(spec(omega), a, std::sqrt(s2), observations);
  const double n = static_cast<double>(kParticles) * observations;
  EXPECT_NEAR(sample.dvy2_phase[kBin], s2, 4.0 * s2 * std::sqrt(2.0 / n));
  EXPECT_GT(sample.dvy2[kBin], s2 + 20.0 * s2 * std::sqrt(2.0 / n));
}

TEST_F(VibratedBin, WithoutVibrationItIsExactlyTheOldDefinition) {
  // No wall vibrates: one phase bin; a drifting mean and noise, compared bit for bit.
  const ExperimentSpec unvibrated = spec(0.0);
  SampleAccumulator accumulator(unvibrated, kParticles);
  EXPECT_EQ(accumulator.phase_bins(), 1);
  const Sample sample = observe(unvibrated, 0.0, 0.03, 300, 1e-3);
  ASSERT_EQ(sample.dvy2_phase.size(), sample.dvy2.size());
  for (std::size_t b = 0; b < sample.dvy2.size(); ++b) {
    EXPECT_EQ(sample.dvy2_phase[b], sample.dvy2[b]) << "bin " << b;
  }
  EXPECT_GT(sample.dvy2[kBin], 0.0);
}

TEST(VibrationPhase, SplitsOmegaTModTwoPiIntoEqualBins) {
  const double width = 2.0 * M_PI / 16;
  const VibrationPhase phase = vibration_phase(0.8, (2.0 * M_PI * 3 + 5.5 * width) / 0.8, 16);
  EXPECT_EQ(phase.bin, 5);
  EXPECT_NEAR(phase.offset, 0.5 * width, 1e-9);
  EXPECT_EQ(vibration_phase(0.8, 123.4, 1).bin, 0);
  EXPECT_EQ(vibration_phase(0.8, 123.4, 1).offset, 0.0);
}

}  // namespace
}  // namespace shearflow
