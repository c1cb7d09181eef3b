#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "couette_observables.hpp"
#include "particle_system.hpp"
#include "ring_drive.hpp"
#include "spec.hpp"

namespace shearflow {

// Everything a Couette run needs to continue bit-exactly: a plain copy for serialisation.
struct CouetteState {
  ExperimentSpec spec;
  ParticleSystem system;
  RingState rings;
  std::vector<std::int32_t> tracers;
  std::vector<double> x_ref, y_ref;  // neighbour-list reference positions
  CouetteSums sums;                  // running sums of the current sample interval
  std::uint64_t step = 0;
  std::uint64_t samples_done = 0;
  std::array<std::uint64_t, 4> rng_state{};
};

// Format version 4 (checkpoint.hpp's envelope): the spec with its geometry, step,
// samples_done, rng state, then the particles, the rings' rest positions, the tracers,
// the reference positions and the sums, field by field; with dynamic friction (the
// spec's b_t > 0) the angular velocities and torques (omega, torque) after them. A spec
// with b_t = 0 (every Couette file before friction) has no spins: they read as 0.
std::vector<std::uint8_t> encode_couette_checkpoint(const CouetteState& state);
// Throws std::invalid_argument for a truncated, corrupted, planar or inconsistent file.
CouetteState decode_couette_checkpoint(std::span<const std::uint8_t> bytes);

}  // namespace shearflow
