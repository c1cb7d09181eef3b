#include "checkpoint.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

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
  EXPECT_EQ(a.dvy2_phase, b.dvy2_phase);
  EXPECT_EQ(a.phi, b.phi);
  for (auto field :
       {&Sample::shear_stress, &Sample::shear_stress_kinetic, &Sample::shear_stress_conservative,
        &Sample::shear_stress_damping, &Sample::wall_stress_top, &Sample::wall_stress_bottom,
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

TEST(Checkpoint, ResumeIsBitExactWithDynamicFriction) {
  ExperimentSpec friction = short_run(12.0);
  friction.b_t = 0.05;
  expect_resume_is_bit_exact(friction, 529);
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

// At the largest dt (the sweep files' 0.1, with its larger skin).
TEST(Checkpoint, ResumeIsBitExactAtTheLargestDt) {
  ExperimentSpec spec = short_run(60.0);
  spec.dt = kMaxDt;
  expect_resume_is_bit_exact(spec, 313);
  spec.vibrated_wall = VibratedWall::Top;
  spec.omega = 1.8;
  expect_resume_is_bit_exact(spec, 287);
}

// The running sums of a vibrated run stopped mid-interval, and its checkpoint.
struct VibratedMidInterval {
  ExperimentSpec spec = short_run(6.0);
  std::vector<std::uint8_t> bytes;
  VibratedMidInterval() {
    spec.vibrated_wall = VibratedWall::Top;
    spec.omega = 0.8;
    Simulation simulation(spec);
    simulation.advance(333, nullptr);  // sample_interval 2 = 200 steps: mid-interval
    bytes = simulation.checkpoint();
  }
};

TEST(Checkpoint, RoundTripKeepsThePhaseResolvedSums) {
  const VibratedMidInterval run;
  const SimulationState state = decode_checkpoint(run.bytes);
  const SampleSums& sums = state.sums;
  const std::size_t slots = sums.count.size() * kVibrationPhaseBins;
  double counted = 0.0;
  for (const auto* array : {&sums.phase_count, &sums.phase_sum_theta, &sums.phase_sum_theta2,
                            &sums.phase_sum_vy, &sums.phase_sum_vy2, &sums.phase_sum_theta_vy}) {
    EXPECT_EQ(array->size(), slots);
  }
  for (double n : sums.phase_count) counted += n;
  double binned = 0.0;
  for (double n : sums.count) binned += n;
  EXPECT_GT(counted, 0.0);
  EXPECT_EQ(counted, binned);  // every observed particle in one phase bin
  EXPECT_EQ(encode_checkpoint(state), run.bytes);
}

// Bytes of the spec in a version 1 or 2 file (put_spec before b_t, bulk_temperature):
// phi, u, b_n, seed, omega, vibrated_wall, amplitude, mode, seven doubles, protocol.
constexpr std::size_t kVersion2SpecBytes = 3 * 8 + 8 + 8 + 1 + 8 + 1 + 7 * 8 + 1;

// An older file of the same state (b_t = bulk_temperature = 0): without version 3's two
// spec doubles and its omega and torque vectors (the payload's last bytes), for version 1
// also without the six per-phase vectors before them; the checksum recomputed.
std::vector<std::uint8_t> as_version(const std::vector<std::uint8_t>& bytes, std::uint32_t version,
                                     std::size_t slots, std::size_t particles) {
  const std::size_t rotation_bytes = 2 * (8 + 8 * particles);
  const std::size_t phase_bytes = version < 2 ? 6 * (8 + 8 * slots) : 0;
  std::vector<std::uint8_t> old(bytes.begin(), bytes.end() - 8 - rotation_bytes - phase_bytes);
  const auto spec_end = old.begin() + 24 + kVersion2SpecBytes;
  old.erase(spec_end, spec_end + 16);
  std::memcpy(old.data() + 8, &version, sizeof version);
  const std::uint64_t payload = old.size() - 24;
  std::memcpy(old.data() + 16, &payload, sizeof payload);
  const std::uint64_t checksum = fnv1a64(old);
  const auto* raw = reinterpret_cast<const std::uint8_t*>(&checksum);
  old.insert(old.end(), raw, raw + sizeof checksum);
  return old;
}

std::vector<std::uint8_t> as_version_1(const std::vector<std::uint8_t>& bytes, std::size_t slots) {
  return as_version(bytes, 1, slots, decode_checkpoint(bytes).system.size());
}

TEST(Checkpoint, Version2IsStillReadWithoutRotationAndResumesBitExactly) {
  Simulation simulation(short_run(6.0));
  simulation.advance(333, nullptr);
  const auto bytes = simulation.checkpoint();
  const SimulationState state = decode_checkpoint(bytes);
  const auto old_bytes = as_version(bytes, 2, 0, state.system.size());
  EXPECT_EQ(inspect_checkpoint(old_bytes).format_version, 2u);
  const SimulationState old = decode_checkpoint(old_bytes);
  EXPECT_EQ(old.spec.b_t, 0.0);
  EXPECT_EQ(old.spec.bulk_temperature, 0.0);
  EXPECT_EQ(old.system.omega, std::vector<double>(state.system.size(), 0.0));
  EXPECT_EQ(encode_checkpoint(old), bytes);
  Simulation resumed = Simulation::resume(short_run(6.0), old_bytes);
  Simulation straight = Simulation::resume(short_run(6.0), bytes);
  const std::vector<Sample> samples = collect(resumed);
  const std::vector<Sample> reference = collect(straight);
  ASSERT_EQ(samples.size(), reference.size());
  for (std::size_t k = 0; k < samples.size(); ++k) expect_identical(samples[k], reference[k]);
}

TEST(Checkpoint, Version1IsStillReadWithEmptyPhaseSumsUnderVibration) {
  const VibratedMidInterval run;
  const SimulationState state = decode_checkpoint(run.bytes);
  const SimulationState old =
      decode_checkpoint(as_version_1(run.bytes, state.sums.phase_count.size()));
  EXPECT_EQ(old.step, state.step);
  EXPECT_EQ(old.sums.sum_vy2, state.sums.sum_vy2);
  EXPECT_EQ(old.sums.phase_count, std::vector<double>(state.sums.phase_count.size(), 0.0));
  EXPECT_EQ(
      inspect_checkpoint(as_version_1(run.bytes, state.sums.phase_count.size())).format_version,
      1u);
  // The run goes on from it: the interval it was in resolves dvy2_phase over its rest
  // only; everything else, and every later sample, is the straight run's.
  Simulation resumed =
      Simulation::resume(run.spec, as_version_1(run.bytes, state.sums.phase_count.size()));
  const std::vector<Sample> samples = collect(resumed);
  Simulation straight(run.spec);
  const std::vector<Sample> reference = collect(straight);
  ASSERT_EQ(samples.size(), 2u);  // indices 1 (resumed mid-interval) and 2
  ASSERT_EQ(reference.size(), 3u);
  EXPECT_EQ(samples[0].dvy2, reference[1].dvy2);
  EXPECT_EQ(samples[0].dvy2_phase.size(), reference[1].dvy2_phase.size());
  expect_identical(samples[1], reference[2]);
}

TEST(Checkpoint, Version1WithoutVibrationRebuildsThePhaseSumsExactly) {
  Simulation simulation(short_run(4.0));
  simulation.advance(333, nullptr);
  const auto bytes = simulation.checkpoint();
  const SimulationState state = decode_checkpoint(bytes);
  const SimulationState old = decode_checkpoint(as_version_1(bytes, state.sums.count.size()));
  EXPECT_EQ(old.sums.phase_count, state.sums.phase_count);
  EXPECT_EQ(old.sums.phase_sum_vy, state.sums.phase_sum_vy);
  EXPECT_EQ(old.sums.phase_sum_vy2, state.sums.phase_sum_vy2);
  EXPECT_EQ(encode_checkpoint(old), bytes);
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
