#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "observables.hpp"
#include "particle_system.hpp"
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
  double shear_modulus = 0.0;        // protocol shear_wave: static G of the packing
};

// Binary checkpoint, format version 1, little-endian host layout:
//   "SHFLCKPT" | u32 version | u32 reserved | u64 payload bytes | payload | u64 FNV-1a-64
// of everything before it. The payload is the state, field by field.
inline constexpr std::uint32_t kCheckpointFormatVersion = 1;

std::vector<std::uint8_t> encode_checkpoint(const SimulationState& state);
// Throws std::invalid_argument for a truncated, corrupted or unknown-version file.
SimulationState decode_checkpoint(std::span<const std::uint8_t> bytes);

std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes);

}  // namespace shearflow
