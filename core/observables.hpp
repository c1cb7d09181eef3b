#pragma once

#include <cstdint>
#include <vector>

#include "force_compute.hpp"
#include "particle_system.hpp"
#include "sample.hpp"
#include "spec.hpp"

namespace shearflow {

// Phase bins of the wall vibration over which <dv_y^2> is resolved: omega t mod 2 pi
// in kVibrationPhaseBins equal parts when a wall vibrates, one bin otherwise.
inline constexpr int kVibrationPhaseBins = 16;
int vibration_phase_bins(const ExperimentSpec& spec);
// The bin of each of the first n disks, clamp(floor(y / height), 0, bins - 1), in a loop
// without branches that the compiler vectorises: clamp(int(y / h), 0, bins - 1) equals
// it for every y (a negative y / h goes to bin 0 either way). The samples' bins, and
// the bulk thermostat's.
void disk_bins(const ParticleSystem& system, std::size_t n, double height, int bins,
               std::vector<std::int32_t>& bin_of);
// The phase bin of time t, floor((omega t mod 2 pi) / (2 pi / phase_bins)), and the
// phase offset inside it in radians, in [0, 2 pi / phase_bins); (0, 0) for one bin.
struct VibrationPhase {
  int bin = 0;
  double offset = 0.0;
};
VibrationPhase vibration_phase(double omega, double time, int phase_bins);

// Running sums over one sample interval (part of a checkpoint).
struct SampleSums {
  std::uint64_t observations = 0;
  std::vector<double> count, sum_vx, sum_vy, sum_vy2, area;  // per bin
  // Per bin and vibration phase bin (index bin * phase_bins + phase), theta = the phase
  // offset inside the phase bin: the sums behind Sample::dvy2_phase.
  std::vector<double> phase_count, phase_sum_theta, phase_sum_theta2;
  std::vector<double> phase_sum_vy, phase_sum_vy2, phase_sum_theta_vy;
  double stress_kinetic = 0.0, stress_conservative = 0.0, stress_damping = 0.0;
  double wall_top = 0.0, wall_bottom = 0.0;
  double kinetic_energy = 0.0, potential_energy = 0.0, contacts = 0.0;

  void reset(int bins, int phase_bins);

  // <dv_y^2> of one bin about the mean at the same vibration phase: in each phase bin p
  // the mean v_y is resolved as a straight line in theta (least squares; a constant when
  // theta takes one value), and the variances about it are averaged with weights n_p / n,
  // n = sum_p n_p. A phase bin of width 2 pi / 16 leaves of a coherent v_y = V cos(omega t)
  // about V^2 / 2 * 3e-5 (a constant per phase bin would leave V^2 / 2 * 1.3e-2). 0 when
  // n = 0. With one phase bin (no vibration) it is exactly <v_y^2> - <v_y>^2 of
  // Sample::dvy2. Divides by n (as dvy2 does): low by a fraction <= 2 phase_bins / n.
  double phase_resolved_variance(int bin, int phase_bins) const;
};

// Accumulates the observables of the paper, in bins of height L_y / bin_count, and
// turns the sums of one interval into a time-averaged Sample.
class SampleAccumulator {
 public:
  SampleAccumulator(const ExperimentSpec& spec, std::size_t bulk_count);

  // Adds one observation of the state at the end of a step, at time `time`.
  void add(SampleSums& sums, const ParticleSystem& system, const PairObservables& pairs,
           double top_force, double bottom_force, double time) const;
  // The time averages of the interval; `sums` is reset for the next one.
  Sample finish(SampleSums& sums, std::uint64_t index, std::uint64_t step, double time,
                double top_displacement) const;

  int bins() const { return bins_; }
  int phase_bins() const { return phase_bins_; }
  double bin_height() const { return bin_height_; }

 private:
  // The parts of add: the per-bin and per-phase velocity sums, the disks' areas per
  // bin, and the scalars (stresses, energies, contacts).
  void add_velocity_sums(SampleSums& sums, const ParticleSystem& system,
                         const VibrationPhase& phase) const;
  void add_areas(SampleSums& sums, const ParticleSystem& system) const;
  void add_scalar_sums(SampleSums& sums, const ParticleSystem& system, const PairObservables& pairs,
                       double top_force, double bottom_force) const;

  ExperimentSpec spec_;
  std::size_t bulk_count_;
  int bins_;
  int phase_bins_;
  double bin_height_;
  // Scratch of add (sized on first use, so one accumulator serves one thread at a time):
  // each particle's bin, each disk's lowest and highest bin, the disks across one edge
  // and their two parts.
  mutable std::vector<std::int32_t> bin_of_, low_of_, high_of_, crossing_;
  mutable std::vector<double> parts_;
};

// j_perp(k_n) = sum_l v_l,y exp(-i k_n x_l) for k_n = 2 pi n / L_x, n = 1..modes, over
// all particles, as (Re j_1, Im j_1, Re j_2, ...): the paper's transverse current.
std::vector<double> transverse_current(const ParticleSystem& system, int modes);

// Area of a disk of radius `radius` centred at height yc that lies below height h.
double disk_area_below(double yc, double radius, double h);

}  // namespace shearflow
