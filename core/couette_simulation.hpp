#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "simulation.hpp"

namespace shearflow {

// The paper's 2D Couette cell (Figs. 13, 14): the prepared annulus, its rings and their
// drive, the integrator and the radial sample accumulator, advanced step by step.
// Deterministic as the planar Simulation, which runs it for a spec of geometry couette.
class CouetteSimulation {
 public:
  // Prepares the packing of `spec` (random positions in the annulus, energy minimum,
  // rings cut).
  explicit CouetteSimulation(const ExperimentSpec& spec);
  // Resumes from checkpoint bytes; `spec` may only differ from the saved one in t_end.
  static CouetteSimulation resume(const ExperimentSpec& spec,
                                  std::span<const std::uint8_t> checkpoint);
  ~CouetteSimulation();
  CouetteSimulation(CouetteSimulation&&) noexcept;
  CouetteSimulation& operator=(CouetteSimulation&&) noexcept;

  std::uint64_t advance(std::uint64_t max_steps, const SampleSink& sink);

  bool finished() const;
  std::uint64_t step() const;
  double time() const;
  double rotations() const;  // Omega t / 2 pi
  std::uint64_t total_steps() const;
  std::uint64_t samples_done() const;
  const ExperimentSpec& spec() const;
  const ParticleSystem& system() const;
  std::uint64_t neighbor_builds() const;  // list builds so far (for the bench)
  const std::vector<std::int32_t>& tracers() const;

  std::vector<std::uint8_t> checkpoint() const;

 private:
  struct Impl;
  explicit CouetteSimulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace shearflow
