#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "analysis/statistics.hpp"
#include "sample.hpp"

// Ensemble averages over the seeds of one parameter point, and time averages of them.
namespace shearflow::analysis {

// The per-bin profiles a Sample carries. VelocityFluctuation is Sample::dvy2 (variance
// over the sample interval), VelocityFluctuationPhase Sample::dvy2_phase (about the
// mean at the same vibration phase); the latter is optional: samples of older engines
// lack it and are left out of its averages.
enum class ProfileQuantity {
  VelocityX,
  VelocityY,
  VelocityFluctuation,
  PackingFraction,
  VelocityFluctuationPhase,
};
// Whether a sample may lack the profile (an empty vector).
bool is_optional(ProfileQuantity quantity);
// The scalars a Sample carries.
enum class ScalarQuantity {
  ShearStress,
  ShearStressKinetic,
  ShearStressConservative,
  ShearStressDamping,
  WallStressTop,
  WallStressBottom,
  TopWallDisplacement,
  Strain,
  KineticEnergy,
  PotentialEnergy,
  ContactNumber,
};

const std::vector<double>& profile_of(const Sample& sample, ProfileQuantity quantity);
double scalar_of(const Sample& sample, ScalarQuantity quantity);

// Ensemble statistics of every sampled quantity at one sample index, over the seeds
// that have reached it. Standard errors are the scatter between seeds / sqrt(seeds),
// NaN with one seed. An optional profile averages over the seeds whose sample has it
// (its count), empty when none has.
struct EnsembleSample {
  std::uint64_t index = 0;
  double time = 0.0;  // the sample time (equal for all seeds of a parameter point)
  std::size_t seeds = 0;

  ProfileEstimate v_x, v_y, dvy2, phi, dvy2_phase;
  Estimate shear_stress, shear_stress_kinetic, shear_stress_conservative, shear_stress_damping;
  Estimate wall_stress_top, wall_stress_bottom, top_wall_displacement, strain;
  Estimate kinetic_energy, potential_energy, contact_number;

  const ProfileEstimate& profile(ProfileQuantity quantity) const;
  const Estimate& scalar(ScalarQuantity quantity) const;
};

// Ensemble averages over seeds (one vector of samples per seed, any order), matched by
// Sample::index, in ascending index. Seeds may have different numbers of samples so far:
// each index averages over the seeds that have it. A seed listing an index twice counts
// once (the first). Throws std::invalid_argument when profiles of one index differ in
// bin count.
std::vector<EnsembleSample> ensemble_average(const std::vector<std::vector<Sample>>& seeds);

// Sample times and one scalar of a series (ensemble means, or one seed's samples), e.g.
// to feed time_average (batch means) with <sigma_xy>(t).
std::vector<double> times_of(const std::vector<EnsembleSample>& ensemble);
std::vector<double> times_of(const std::vector<Sample>& samples);
std::vector<double> scalar_series(const std::vector<EnsembleSample>& ensemble,
                                  ScalarQuantity quantity);
std::vector<double> scalar_series(const std::vector<Sample>& samples, ScalarQuantity quantity);

// Time average over a window of the ensemble-mean profile: the plain mean over the
// ensemble samples inside the window. standard_error is the scatter of those means
// over time / sqrt(samples) (a lower bound for correlated samples); count = samples.
// Throws std::invalid_argument when the window holds no sample.
ProfileEstimate time_average_profile(const std::vector<EnsembleSample>& ensemble,
                                     ProfileQuantity quantity, const TimeWindow& window);

// Time-then-ensemble average of a profile: each seed's samples inside the window are
// time-averaged, then those per-seed averages are averaged over seeds. Seeds are
// independent, so standard_error (between seeds / sqrt(seeds)) is honest even for
// correlated samples; count = seeds with at least one sample in the window (that has
// the profile, for an optional one). Throws std::invalid_argument when no seed has a
// sample in the window.
ProfileEstimate time_average_profile(const std::vector<std::vector<Sample>>& seeds,
                                     ProfileQuantity quantity, const TimeWindow& window);

// The same for a scalar, e.g. <sigma_xy>_t over seeds (Figs. 10, 11). With no sample in
// the window: count 0 and NaN mean. For a single long run use time_average (batch means).
Estimate time_average_scalar(const std::vector<std::vector<Sample>>& seeds, ScalarQuantity quantity,
                             const TimeWindow& window);

}  // namespace shearflow::analysis
