#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "run_end.hpp"
#include "sample.hpp"
#include "spec.hpp"

namespace shearflow {

struct ParticleSystem;
class CouetteSimulation;

using SampleSink = std::function<void(const Sample&)>;

// A planar-shear experiment: the prepared packing, its walls and drive, the
// integrator and the sample accumulator, advanced step by step. Deterministic: a
// spec fixes every bit of the trajectory, and a checkpoint resumes it bit-exactly.
// A spec of geometry couette runs a CouetteSimulation behind the same interface.
class Simulation {
 public:
  // Prepares the packing of `spec` (random positions, energy minimum, walls cut).
  explicit Simulation(const ExperimentSpec& spec);
  // Resumes from checkpoint bytes; `spec` may only differ from the saved one in t_end.
  // Throws std::invalid_argument for truncated, corrupted or mismatched checkpoints.
  static Simulation resume(const ExperimentSpec& spec, std::span<const std::uint8_t> checkpoint);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Advances at most `max_steps` steps, not beyond t_end nor beyond the sample that
  // decides a run of end_at decided; each completed sample goes to `sink`. Returns the
  // steps taken.
  std::uint64_t advance(std::uint64_t max_steps, const SampleSink& sink);

  // At t_end, or (end_at decided) decided before it.
  bool finished() const;
  // end_at decided: the run's decision so far (core/run_end.hpp); Open otherwise.
  RunDecision decision() const;
  std::uint64_t step() const;
  double time() const;
  double rotations() const;  // geometry couette: Omega t / 2 pi; 0 for planar
  std::uint64_t total_steps() const;
  std::uint64_t samples_done() const;
  const ExperimentSpec& spec() const;
  const ParticleSystem& system() const;
  // Neighbour-list builds since this object was made or resumed (for benchmarks).
  std::uint64_t neighbor_builds() const;

  // The complete state as a versioned, checksummed binary checkpoint.
  std::vector<std::uint8_t> checkpoint() const;

 private:
  struct Impl;
  explicit Simulation(std::unique_ptr<Impl> impl);
  explicit Simulation(std::unique_ptr<CouetteSimulation> couette);
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<CouetteSimulation> couette_;  // geometry couette: impl_ is empty
};

}  // namespace shearflow

namespace shearflow {

// What a checkpoint says about itself, read without building a Simulation.
struct CheckpointInfo {
  std::uint32_t format_version = 0;
  std::uint64_t step = 0;
  double time = 0.0;
  std::uint64_t samples_done = 0;  // samples 0 .. samples_done-1 precede this state
  ExperimentSpec spec;
  // Format 5 (end_at decided): the run's decision at this state; Open otherwise. A decided
  // run ends here, with samples_done samples, before its t_end.
  RunDecision decision = RunDecision::Open;
};

// Checks magic, version, length and checksum and reads the header; throws
// std::invalid_argument saying what is wrong with a truncated or corrupted file.
CheckpointInfo inspect_checkpoint(std::span<const std::uint8_t> bytes);

}  // namespace shearflow
