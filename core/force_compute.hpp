#pragma once

#include <cstdint>

#include "contact_law.hpp"
#include "neighbor_list.hpp"
#include "particle_system.hpp"

namespace shearflow {

// Pair sums that the observables need, from the same loop that computes forces.
struct PairObservables {
  double virial_xy_conservative = 0.0;  // sum over pairs of r_ij,x F_ij,y (spring part)
  double virial_xy_damping = 0.0;       // the same for the damping part
  double potential_energy = 0.0;        // sum of V over overlapping pairs
  std::uint64_t bulk_contacts = 0;      // overlapping pairs counted once per bulk member
};

// Computes the pair forces of the contact law over a neighbour list, using Newton's
// third law (each pair once). Overwrites fx, fy of every particle; with b_t > 0 (dynamic
// friction) also the torques, from a separate tangential pass (the b_t = 0 path is the
// normal loop alone, and leaves torque untouched).
class ForceCompute {
 public:
  explicit ForceCompute(double b_n, double b_t = 0.0) : law_{b_n}, tangential_{b_t} {}

  void compute(ParticleSystem& system, const NeighborList& list) const;
  PairObservables compute_observed(ParticleSystem& system, const NeighborList& list) const;
  // Total potential energy of the listed pairs (no forces written).
  double potential_energy(const ParticleSystem& system, const NeighborList& list) const;

 private:
  template <bool kObserve>
  PairObservables loop(ParticleSystem& system, const NeighborList& list) const;

  // Adds the tangential damping forces and torques of every overlapping pair; returns
  // sum r_ij,x F_t,ij,y over them (the virial of the tangential damping).
  double tangential_pass(ParticleSystem& system, const NeighborList& list) const;

  HarmonicDampedContact law_;
  TangentialDampedContact tangential_;
};

}  // namespace shearflow
