#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "checkpoint.hpp"
#include "simulation.hpp"

namespace shearflow {
namespace {

ExperimentSpec short_run(double t_end) {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 12;
  spec.u = 0.364;
  spec.L_y = 16.0;
  spec.aspect = 0.6;
  spec.t_end = t_end;
  spec.sample_interval = 2.0;
  return spec;
}

std::vector<Sample> collect(Simulation& simulation, std::uint64_t max_steps = UINT64_MAX) {
  std::vector<Sample> samples;
  simulation.advance(max_steps, [&](const Sample& s) { samples.push_back(s); });
  return samples;
}

// Bitwise equality of every field of two samples.
void expect_identical(const Sample& a, const Sample& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof(double)), 0);
  EXPECT_EQ(a.v_x, b.v_x);
  EXPECT_EQ(a.v_y, b.v_y);
  EXPECT_EQ(a.dvy2, b.dvy2);
  EXPECT_EQ(a.phi, b.phi);
  for (auto field : {&Sample::shear_stress, &Sample::shear_stress_kinetic,
                     &Sample::shear_stress_conservative, &Sample::shear_stress_damping,
                     &Sample::wall_stress_top, &Sample::wall_stress_bottom,
                     &Sample::top_wall_displacement, &Sample::strain, &Sample::kinetic_energy,
                     &Sample::potential_energy, &Sample::contact_number}) {
    EXPECT_EQ(std::memcmp(&(a.*field), &(b.*field), sizeof(double)), 0);
  }
}

void expect_resume_is_bit_exact(ExperimentSpec spec, std::uint64_t stop_step) {
  Simulation straight(spec);
  const std::vector<Sample> reference = collect(straight);

  Simulation first(spec);
  std::vector<Sample> resumed = collect(first, stop_step);
  const auto bytes = first.checkpoint();
  Simulation second = Simulation::resume(spec, bytes);
  EXPECT_EQ(second.step(), stop_step);
  for (const Sample& s : collect(second)) resumed.push_back(s);

  ASSERT_EQ(resumed.size(), reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) expect_identical(resumed[k], reference[k]);
  EXPECT_EQ(second.checkpoint(), straight.checkpoint());
}

TEST(Checkpoint, ResumeIsBitExactMidInterval) {
  expect_resume_is_bit_exact(short_run(20.0), 737);  // not on a sample boundary
}

TEST(Checkpoint, ResumeIsBitExactWithVibrationAndStressMode) {
  ExperimentSpec vibrated = short_run(12.0);
  vibrated.vibrated_wall = VibratedWall::Bottom;
  vibrated.omega = 0.8;
  expect_resume_is_bit_exact(vibrated, 555);
  ExperimentSpec stress = short_run(12.0);
  stress.mode = DriveMode::Stress;
  stress.u = 0.0;
  stress.stress = 2e-3;
  stress.vibrated_wall = VibratedWall::Top;
  stress.omega = 1.4;
  expect_resume_is_bit_exact(stress, 401);
}

TEST(Checkpoint, LaterTEndExtendsTheSameTrajectory) {
  Simulation long_run(short_run(16.0));
  const auto reference = collect(long_run);
  Simulation short_one(short_run(8.0));
  auto samples = collect(short_one);
  EXPECT_TRUE(short_one.finished());
  Simulation extended = Simulation::resume(short_run(16.0), short_one.checkpoint());
  for (const Sample& s : collect(extended)) samples.push_back(s);
  ASSERT_EQ(samples.size(), reference.size());
  for (std::size_t k = 0; k < samples.size(); ++k) expect_identical(samples[k], reference[k]);
}

TEST(Checkpoint, InspectReadsTheHeader) {
  Simulation simulation(short_run(4.0));
  simulation.advance(250, nullptr);
  const CheckpointInfo info = inspect_checkpoint(simulation.checkpoint());
  EXPECT_EQ(info.step, 250u);
  EXPECT_EQ(info.samples_done, 1u);
  EXPECT_TRUE(same_trajectory(info.spec, short_run(4.0)));
}

class CorruptCheckpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    Simulation simulation(short_run(2.0));
    simulation.advance(30, nullptr);
    bytes_ = simulation.checkpoint();
  }
  void expect_refused(const std::vector<std::uint8_t>& bytes, const std::string& words) {
    try {
      Simulation::resume(short_run(2.0), bytes);
      FAIL() << "accepted a bad checkpoint; expected: " << words;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(words), std::string::npos) << error.what();
    }
  }
  std::vector<std::uint8_t> bytes_;
};

TEST_F(CorruptCheckpoint, FlippedByteIsRefused) {
  for (std::size_t at : {std::size_t{40}, bytes_.size() / 2, bytes_.size() - 9}) {
    auto bad = bytes_;
    bad[at] ^= 0x10;
    expect_refused(bad, "checksum");
  }
}

TEST_F(CorruptCheckpoint, TruncatedFileIsRefused) {
  expect_refused({bytes_.begin(), bytes_.begin() + 100}, "truncated");
  expect_refused({bytes_.begin(), bytes_.begin() + 10}, "truncated");
}

TEST_F(CorruptCheckpoint, WrongMagicOrVersionIsRefused) {
  auto bad = bytes_;
  bad[0] = 'X';
  expect_refused(bad, "magic");
  bad = bytes_;
  bad[8] = 99;
  expect_refused(bad, "version");
}

TEST_F(CorruptCheckpoint, CheckpointOfAnotherSpecIsRefusedNamingTheKey) {
  ExperimentSpec other = short_run(2.0);
  other.u = 0.1;
  try {
    Simulation::resume(other, bytes_);
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'u'"), std::string::npos) << error.what();
  }
  other = short_run(2.0);
  other.seed = 99;
  EXPECT_THROW(Simulation::resume(other, bytes_), std::invalid_argument);
}

}  // namespace
}  // namespace shearflow
