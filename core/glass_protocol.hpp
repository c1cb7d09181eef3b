#pragma once

#include <cstdint>
#include <vector>

#include "particle_system.hpp"
#include "rng.hpp"
#include "sample.hpp"
#include "spec.hpp"

// Protocol glass: the prepared doubly periodic packing, no walls, no damping, under a
// Langevin thermostat that walks down the spec's temperatures (docs/PROTOCOL.md).
namespace shearflow {

// Langevin friction gamma of the thermostat: 1/gamma = 10 time units, about five
// small-small collision times, so the dynamics between collisions stay Newtonian.
inline constexpr double kGlassLangevinFriction = 0.1;
// S(k) in bins of this width from k = 0 to kStructureMaxK (wave numbers in 1/small diameter).
inline constexpr double kStructureBinWidth = 0.1;
inline constexpr double kStructureMaxK = 10.0;
// k_0: the largest S(k), smoothed over |k| +- kPeakSmoothing, with k in the first-peak
// window [kPeakWindowLow, kPeakWindowHigh] (2 pi / k_0 near the mean diameter 1.2).
inline constexpr double kPeakWindowLow = 3.0;
inline constexpr double kPeakWindowHigh = 8.0;
inline constexpr double kPeakSmoothing = 0.25;
// Wave vectors of density_modes and the self parts: ||k| - k_0| <= this.
inline constexpr double kDensityShellHalfWidth = 0.15;
// Time origins of the self part per temperature, and the cage: the disks within
// kCageRange s_ij of a disk at the origin (the first shell of g(r)).
inline constexpr int kSelfOrigins = 4;
inline constexpr double kCageRange = 1.4;

// Where a step boundary lies in the temperature schedule.
struct ScheduleStep {
  std::size_t temperature_index = 0;  // index into spec.temperatures
  std::uint64_t offset = 0;           // steps since that temperature began
};

// The schedule in steps: temperature T_i for the steps after boundary
// i * steps_per_temperature, the last one past the end of the list.
class GlassSchedule {
 public:
  explicit GlassSchedule(const ExperimentSpec& spec);
  // The temperature of the steps that follow boundary `step` (step counts completed steps).
  ScheduleStep at(std::uint64_t step) const;
  double temperature(std::uint64_t step) const;
  std::uint64_t equilibration_steps() const { return equilibration_steps_; }
  // Boundaries (offsets) where a time origin of the self part begins.
  bool is_origin(const ScheduleStep& where) const;

 private:
  std::vector<double> temperatures_;
  std::uint64_t steps_per_temperature_;
  std::uint64_t equilibration_steps_;
  std::uint64_t origin_spacing_;
};

// Langevin "O" step after each velocity-Verlet step, for all particles:
//   v <- c v + sqrt((1 - c^2) T) xi,  c = exp(-gamma dt),
// which leaves the Maxwell distribution at T invariant (Bussi & Parrinello, PRE 75,
// 056707 (2007)). xi has zero mean and unit variance, uniform on [-sqrt 3, sqrt 3]: each
// kick is a fraction sqrt(2 gamma dt) of the thermal speed, so the velocities are
// Gaussian by the central limit theorem while one random number costs no logarithm.
void langevin_kick(ParticleSystem& system, double temperature, double dt, Rng& rng);

// Sets random velocities of zero total momentum with kinetic energy per particle T.
void set_velocities(ParticleSystem& system, double temperature, Rng& rng);

// The protocol's state beyond the particles (part of a checkpoint).
struct GlassState {
  double k_0 = 0.0;
  // Unwrapped positions, advanced at each sample by the minimum-image displacement since
  // the last one (last_x, last_y, as the neighbour list left them wrapped).
  std::vector<double> unwrapped_x, unwrapped_y, last_x, last_y;
  // Live time origins of the current temperature: the step each began, unwrapped positions.
  std::vector<std::uint64_t> origin_steps;
  std::vector<std::vector<double>> origin_x, origin_y;
};

// The wave vectors k = 2 pi (n / L_x, m / L_y) of the half plane (n > 0, or n = 0 and
// m > 0) with |k| < kStructureMaxK.
struct WaveVectors {
  std::vector<int> n, m;
  std::vector<double> magnitude;
};
WaveVectors half_plane_wave_vectors(double box_x, double box_y, double max_k);

// rho_k = sum_l exp(-i k . r_l) for each wave vector, as (Re, Im) pairs.
std::vector<double> density_modes(const ParticleSystem& system, const WaveVectors& vectors);

// Samples the glass observables of GlassSample at the end of each sample interval.
class GlassObserver {
 public:
  GlassObserver(const ExperimentSpec& spec, const ParticleSystem& system, const GlassState& state);

  // k_0 from the S(k) of the prepared packing, the unwrapped positions, and the first
  // origin when there is no equilibration.
  GlassState initial_state(const ParticleSystem& system);
  // At the end of the sample interval ending at `step`: advances the unwrapped positions,
  // measures, and starts or drops time origins for the next interval.
  GlassSample observe(GlassState& state, const ParticleSystem& system, std::uint64_t step,
                      std::uint64_t steps_per_sample);

  const GlassSchedule& schedule() const { return schedule_; }

 private:
  void add_origin(GlassState& state, const ParticleSystem& system, std::uint64_t step);
  std::vector<std::int32_t> cage_of(const ParticleSystem& system, const std::vector<double>& x,
                                    const std::vector<double>& y) const;

  GlassSchedule schedule_;
  double dt_;
  WaveVectors all_;
  // Per origin, its cages as CSR: cage_start[o][l] .. cage_start[o][l + 1] in cage_members[o].
  std::vector<std::vector<std::int32_t>> cage_start_, cage_members_;
};

}  // namespace shearflow
