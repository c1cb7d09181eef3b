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
// the widest kernel the CPU has (AVX-512, AVX2, scalar); all give the same bits. With
// b_t > 0 (dynamic friction) also the torques, from a separate tangential pass (the
// b_t = 0 path is the normal loop alone, and leaves torque untouched).
// One object per thread: the SIMD kernels' scratch arrays live in it.
class ForceCompute {
 public:
  explicit ForceCompute(double b_n, double b_t = 0.0) : ForceCompute(b_n, best_kernel(), b_t) {}
  // With a given kernel (which must be available).
  ForceCompute(double b_n, PairKernel kernel, double b_t = 0.0);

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

  // Adds the tangential damping forces and torques of every overlapping pair; returns
  // sum r_ij,x F_t,ij,y over them (the virial of the tangential damping).
  double tangential_pass(ParticleSystem& system, const NeighborList& list) const;

  HarmonicDampedContact law_;
  TangentialDampedContact tangential_;
  PairKernel kernel_;
  // The SIMD kernels' interleaved copies of positions and velocities, and the forces
  // they write per pair (scratch, hence mutable).
  mutable std::vector<double> xy_, vxy_, signed_forces_;
};

// "scalar", "avx2", "avx512".
const char* to_string(PairKernel kernel);

}  // namespace shearflow
