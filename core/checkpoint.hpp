#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "glass_protocol.hpp"
#include "observables.hpp"
#include "particle_system.hpp"
#include "run_end.hpp"
#include "simulation.hpp"
#include "spec.hpp"
#include "wall_drive.hpp"

namespace shearflow {

// Everything a run needs to continue bit-exactly: a plain copy for serialisation.
struct SimulationState {
  ExperimentSpec spec;
  ParticleSystem system;
  WallState walls;
  std::vector<double> x_ref, y_ref;  // neighbour-list reference positions
  SampleSums sums;                   // running sums of the current sample interval
  std::uint64_t step = 0;
  std::uint64_t samples_done = 0;
  std::array<std::uint64_t, 4> rng_state{};
  double shear_modulus = 0.0;  // protocol shear_wave: static G of the packing
  GlassState glass;            // protocol glass only
  RunEndState run_end;         // end_at decided only
};

// Binary checkpoint, format version 3, little-endian host layout:
//   "SHFLCKPT" | u32 version | u32 reserved | u64 payload bytes | payload | u64 FNV-1a-64
// of everything before it. The payload is the state, field by field. Version 2 appends
// the per-phase sums of SampleSums (phase_count, phase_sum_theta, phase_sum_theta2,
// phase_sum_vy, phase_sum_vy2, phase_sum_theta_vy) to the payload of version 1; version 1 is still
// read (see decode_checkpoint). Version 3 appends b_t and bulk_temperature to the spec
// and the angular velocities and torques (omega, torque) to the end of the payload;
// versions 1 and 2 read as b_t = 0, bulk_temperature = 0, omega = torque = 0.
// Protocol glass (code 2, new in version 3) adds its schedule after b_t and
// bulk_temperature and its GlassState at the very end of the payload; the payload of
// every other protocol is as above.
// Version 4 is the Couette cell's (couette_checkpoint.hpp): the version 3 spec plus the
// geometry and R_1, R_2, Omega, then the Couette state; planar runs write version 3.
// Version 5 is a planar run with end_at = decided: the spec of version 4 (geometry
// planar, R_1 = R_2 = Omega = 0) plus end_at, and after samples_done its RunEndState
// (decision as one byte, window_time, window_min, window_max); the rest as version 3. Every other
// planar run still writes version 3, byte for byte as before. Version 6 is a planar run
// whose observation_interval is not the default 0.2: version 5's layout (its run-end
// state too, whatever end_at is) with observation_interval after end_at.
inline constexpr std::uint32_t kCheckpointFormatVersion = 3;
inline constexpr std::uint32_t kCouetteCheckpointFormatVersion = 4;
inline constexpr std::uint32_t kDecidedEndCheckpointFormatVersion = 5;
inline constexpr std::uint32_t kObservationIntervalCheckpointFormatVersion = 6;
inline constexpr std::uint32_t kOldestCheckpointFormatVersion = 1;
inline constexpr std::uint32_t kNewestCheckpointFormatVersion = 6;

// The version a run of `spec` writes (3, 4 or 5, as above).
std::uint32_t checkpoint_format_version(const ExperimentSpec& spec);

std::vector<std::uint8_t> encode_checkpoint(const SimulationState& state);
// Throws std::invalid_argument for a truncated, corrupted or unknown-version file. A
// version 1 file has no per-phase sums: without vibration they equal the per-bin sums
// and are rebuilt exactly; with vibration they restart empty, so the first sample after
// the resume resolves dvy2_phase over the rest of its interval only.
SimulationState decode_checkpoint(std::span<const std::uint8_t> bytes);

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes);

}  // namespace shearflow
