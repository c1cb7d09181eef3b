#pragma once

#include <cstdint>
#include <vector>

#include "couette_forces.hpp"
#include "particle_system.hpp"
#include "sample.hpp"
#include "spec.hpp"

namespace shearflow {

// Running sums of one sample interval of the Couette cell (part of a checkpoint).
struct CouetteSums {
  std::uint64_t observations = 0;
  std::vector<double> count, sum_vtheta, sum_vtheta2, sum_vr, area;  // per radial bin
  double torque_inner = 0.0, torque_outer = 0.0;
  double kinetic_energy = 0.0, potential_energy = 0.0, contacts = 0.0;

  void reset(int bins);
};

// Accumulates the Couette observables and turns an interval's sums into a Sample:
// radial bins of width (R_2 - R_1) / bin_count from R_1 (a bulk particle that strays
// past R_1 or R_2 counts in the first or last bin), theta counter-clockwise.
class CouetteAccumulator {
 public:
  CouetteAccumulator(const ExperimentSpec& spec, std::size_t bulk_count);

  // One observation, after the forces and the final kick of a step.
  void add(CouetteSums& sums, const ParticleSystem& system, const CouettePairSums& pairs) const;
  // The time averages of the interval, the rotations Omega t / 2 pi and the tracers at
  // its end; `sums` is reset for the next interval.
  Sample finish(CouetteSums& sums, const ParticleSystem& system,
                const std::vector<std::int32_t>& tracers, std::uint64_t index, std::uint64_t step,
                double time) const;

  int bins() const { return bins_; }
  double bin_width() const { return bin_width_; }

 private:
  int bin_of(double r) const;

  ExperimentSpec spec_;
  std::size_t bulk_count_;
  int bins_;
  double bin_width_;
  mutable std::vector<double> radius_of_;  // add's scratch: each bulk disk's r
};

// Rotations of the inner ring at time t: Omega t / 2 pi.
double couette_rotations(const ExperimentSpec& spec, double time);

}  // namespace shearflow
