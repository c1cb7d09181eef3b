#pragma once

#include <cstdint>
#include <vector>

#include "contact_law.hpp"
#include "neighbor_list.hpp"
#include "pair_kernel.hpp"
#include "particle_system.hpp"

namespace shearflow {

// Computes the pair forces of the contact law over a neighbour list, using Newton's
// third law (each pair once). Overwrites fx, fy of every particle. The loop runs on
// the widest kernel the CPU has (AVX-512, AVX2, scalar); all give the same bits.
// One object per thread: the SIMD kernels' scratch arrays live in it.
class ForceCompute {
 public:
  explicit ForceCompute(double b_n) : ForceCompute(b_n, best_kernel()) {}
  // With a given kernel (which must be available).
  ForceCompute(double b_n, PairKernel kernel);

  void compute(ParticleSystem& system, const NeighborList& list) const;
  PairObservables compute_observed(ParticleSystem& system, const NeighborList& list) const;
  // Total potential energy of the listed pairs (no forces written).
  double potential_energy(const ParticleSystem& system, const NeighborList& list) const;

  PairKernel kernel() const { return kernel_; }
  // True when this build and this CPU can run `kernel`.
  static bool available(PairKernel kernel);
  // The widest available kernel.
  static PairKernel best_kernel();

 private:
  PairObservables loop(ParticleSystem& system, const NeighborList& list, bool observe) const;

  HarmonicDampedContact law_;
  PairKernel kernel_;
  // The SIMD kernels' interleaved copies of positions, velocities and forces
  // (scratch, hence mutable).
  mutable std::vector<double> xy_, vxy_, fxy_;
};

// "scalar", "avx2", "avx512".
const char* to_string(PairKernel kernel);

}  // namespace shearflow
