#pragma once

#include <cstdint>
#include <vector>

#include "force_compute.hpp"
#include "particle_system.hpp"
#include "sample.hpp"
#include "spec.hpp"

namespace shearflow {

// Running sums over one sample interval (part of a checkpoint).
struct SampleSums {
  std::uint64_t observations = 0;
  std::vector<double> count, sum_vx, sum_vy, sum_vy2, area;  // per bin
  double stress_kinetic = 0.0, stress_conservative = 0.0, stress_damping = 0.0;
  double wall_top = 0.0, wall_bottom = 0.0;
  double kinetic_energy = 0.0, potential_energy = 0.0, contacts = 0.0;

  void reset(int bins);
};

// Accumulates the observables of the paper, in bins of height L_y / bin_count, and
// turns the sums of one interval into a time-averaged Sample.
class SampleAccumulator {
 public:
  SampleAccumulator(const ExperimentSpec& spec, std::size_t bulk_count);

  // Adds one observation of the state at the end of a step.
  void add(SampleSums& sums, const ParticleSystem& system, const PairObservables& pairs,
           double top_force, double bottom_force) const;
  // The time averages of the interval; `sums` is reset for the next one.
  Sample finish(SampleSums& sums, std::uint64_t index, std::uint64_t step, double time,
                double top_displacement) const;

  int bins() const { return bins_; }
  double bin_height() const { return bin_height_; }

 private:
  ExperimentSpec spec_;
  std::size_t bulk_count_;
  int bins_;
  double bin_height_;
};

// j_perp(k_n) = sum_l v_l,y exp(-i k_n x_l) for k_n = 2 pi n / L_x, n = 1..modes, over
// all particles, as (Re j_1, Im j_1, Re j_2, ...): the paper's transverse current.
std::vector<double> transverse_current(const ParticleSystem& system, int modes);

// Area of a disk of radius `radius` centred at height yc that lies below height h.
double disk_area_below(double yc, double radius, double h);

}  // namespace shearflow
