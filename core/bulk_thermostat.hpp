#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "particle_system.hpp"
#include "rng.hpp"
#include "spec.hpp"

namespace shearflow {

// Coupling rate gamma of the bulk thermostat: velocities relax to the local mean flow in
// 1 / gamma = 10 time units, about five small-small collision times (2.2), so that
// collisions, not the thermostat, set the dynamics on the scale of one contact.
inline constexpr double kBulkThermostatRate = 0.1;

// A profile-unbiased Langevin thermostat for the bulk of a sheared cell, at temperature
// T = spec.bulk_temperature (unit mass, k_B = 1: <dv_x^2> = <dv_y^2> = T). Each bulk disk
// i in bin b (the samples' bins, height L_y / bin_count) feels
//   F_i = -gamma (v_i - <v>_b) + sqrt(2 gamma T / dt) (xi_i - <xi>_b),
// <v>_b the mean velocity of the bin's disks at this step, xi_i independent noise of zero
// mean and unit variance per component (uniform, as LAMMPS' fix langevin uses), <xi>_b its
// bin mean. Both terms sum to zero over every bin, so the thermostat exerts no force on the
// mean flow v_x(y), whatever its shape: it acts on the velocity relative to the local flow
// only. (A thermostat about the linear profile u y / L_y would drag the flow toward the
// very profile whose emergence is under test; one about v = 0 would fight the shear.) With
// the bin mean removed, a bin of n disks has n - 1 thermal degrees of freedom per
// component, each at T. Added to the forces after the pair forces, so that it sees the
// half-step velocities, as the damping force does.
class BulkThermostat {
 public:
  BulkThermostat(const ExperimentSpec& spec, std::size_t bulk_count);

  // Adds the thermostat force to fx, fy of the bulk disks, drawing 2 numbers a disk.
  void apply(ParticleSystem& system, Rng& rng);

 private:
  std::size_t bulk_count_;
  int bins_;
  double bin_height_;
  double noise_amplitude_;  // sqrt(2 gamma T / dt)
  std::vector<std::int32_t> bin_of_;
  std::vector<double> noise_x_, noise_y_;
  // Per bin: the disks, and the sums of v and of the noise (then their means).
  std::vector<double> count_, sum_vx_, sum_vy_, sum_noise_x_, sum_noise_y_;
};

}  // namespace shearflow
