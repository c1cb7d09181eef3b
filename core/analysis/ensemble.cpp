#include "analysis/ensemble.hpp"

#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

namespace {

constexpr ProfileQuantity kProfiles[] = {
    ProfileQuantity::VelocityX, ProfileQuantity::VelocityY, ProfileQuantity::VelocityFluctuation,
    ProfileQuantity::PackingFraction, ProfileQuantity::VelocityFluctuationPhase};
constexpr ScalarQuantity kScalars[] = {ScalarQuantity::ShearStress,
                                       ScalarQuantity::ShearStressKinetic,
                                       ScalarQuantity::ShearStressConservative,
                                       ScalarQuantity::ShearStressDamping,
                                       ScalarQuantity::WallStressTop,
                                       ScalarQuantity::WallStressBottom,
                                       ScalarQuantity::TopWallDisplacement,
                                       ScalarQuantity::Strain,
                                       ScalarQuantity::KineticEnergy,
                                       ScalarQuantity::PotentialEnergy,
                                       ScalarQuantity::ContactNumber};

// The field of an EnsembleSample (const or not) that holds a quantity.
template <class E>
auto& profile_field(E& e, ProfileQuantity quantity) {
  switch (quantity) {
    case ProfileQuantity::VelocityX:
      return e.v_x;
    case ProfileQuantity::VelocityY:
      return e.v_y;
    case ProfileQuantity::VelocityFluctuation:
      return e.dvy2;
    case ProfileQuantity::PackingFraction:
      return e.phi;
    case ProfileQuantity::VelocityFluctuationPhase:
      return e.dvy2_phase;
  }
  throw std::invalid_argument("EnsembleSample: unknown profile quantity");
}
template <class E>
auto& scalar_field(E& e, ScalarQuantity quantity) {
  switch (quantity) {
    case ScalarQuantity::ShearStress:
      return e.shear_stress;
    case ScalarQuantity::ShearStressKinetic:
      return e.shear_stress_kinetic;
    case ScalarQuantity::ShearStressConservative:
      return e.shear_stress_conservative;
    case ScalarQuantity::ShearStressDamping:
      return e.shear_stress_damping;
    case ScalarQuantity::WallStressTop:
      return e.wall_stress_top;
    case ScalarQuantity::WallStressBottom:
      return e.wall_stress_bottom;
    case ScalarQuantity::TopWallDisplacement:
      return e.top_wall_displacement;
    case ScalarQuantity::Strain:
      return e.strain;
    case ScalarQuantity::KineticEnergy:
      return e.kinetic_energy;
    case ScalarQuantity::PotentialEnergy:
      return e.potential_energy;
    case ScalarQuantity::ContactNumber:
      return e.contact_number;
  }
  throw std::invalid_argument("EnsembleSample: unknown scalar quantity");
}

// Per-bin running means of profiles that must all have the same bin count.
struct ProfileAccumulator {
  std::vector<RunningMean> bins;
  void add(const std::vector<double>& profile, const char* what, std::uint64_t index) {
    if (bins.empty()) bins.resize(profile.size());
    if (profile.size() != bins.size()) {
      throw std::invalid_argument(std::string("ensemble: ") + what + " at sample " +
                                  std::to_string(index) + " has " + std::to_string(profile.size()) +
                                  " bins, expected " + std::to_string(bins.size()));
    }
    for (std::size_t b = 0; b < profile.size(); ++b) bins[b].add(profile[b]);
  }
  std::size_t count() const { return bins.empty() ? 0 : bins[0].count(); }
  ProfileEstimate estimate() const {
    ProfileEstimate e;
    e.mean.reserve(bins.size());
    e.standard_error.reserve(bins.size());
    for (const auto& bin : bins) {
      e.mean.push_back(bin.mean());
      e.standard_error.push_back(bin.standard_error());
      e.count = bin.count();
    }
    return e;
  }
};

const char* profile_name(ProfileQuantity q) {
  switch (q) {
    case ProfileQuantity::VelocityX:
      return "v_x";
    case ProfileQuantity::VelocityY:
      return "v_y";
    case ProfileQuantity::VelocityFluctuation:
      return "dvy2";
    case ProfileQuantity::PackingFraction:
      return "phi";
    case ProfileQuantity::VelocityFluctuationPhase:
      return "dvy2_phase";
  }
  return "profile";
}

}  // namespace

const std::vector<double>& profile_of(const Sample& sample, ProfileQuantity quantity) {
  switch (quantity) {
    case ProfileQuantity::VelocityX:
      return sample.v_x;
    case ProfileQuantity::VelocityY:
      return sample.v_y;
    case ProfileQuantity::VelocityFluctuation:
      return sample.dvy2;
    case ProfileQuantity::PackingFraction:
      return sample.phi;
    case ProfileQuantity::VelocityFluctuationPhase:
      return sample.dvy2_phase;
  }
  throw std::invalid_argument("profile_of: unknown quantity");
}

bool is_optional(ProfileQuantity quantity) {
  return quantity == ProfileQuantity::VelocityFluctuationPhase;
}

double scalar_of(const Sample& sample, ScalarQuantity quantity) {
  switch (quantity) {
    case ScalarQuantity::ShearStress:
      return sample.shear_stress;
    case ScalarQuantity::ShearStressKinetic:
      return sample.shear_stress_kinetic;
    case ScalarQuantity::ShearStressConservative:
      return sample.shear_stress_conservative;
    case ScalarQuantity::ShearStressDamping:
      return sample.shear_stress_damping;
    case ScalarQuantity::WallStressTop:
      return sample.wall_stress_top;
    case ScalarQuantity::WallStressBottom:
      return sample.wall_stress_bottom;
    case ScalarQuantity::TopWallDisplacement:
      return sample.top_wall_displacement;
    case ScalarQuantity::Strain:
      return sample.strain;
    case ScalarQuantity::KineticEnergy:
      return sample.kinetic_energy;
    case ScalarQuantity::PotentialEnergy:
      return sample.potential_energy;
    case ScalarQuantity::ContactNumber:
      return sample.contact_number;
  }
  throw std::invalid_argument("scalar_of: unknown quantity");
}

const ProfileEstimate& EnsembleSample::profile(ProfileQuantity quantity) const {
  return profile_field(*this, quantity);
}

const Estimate& EnsembleSample::scalar(ScalarQuantity quantity) const {
  return scalar_field(*this, quantity);
}

std::vector<EnsembleSample> ensemble_average(const std::vector<std::vector<Sample>>& seeds) {
  struct Accumulator {
    double time = 0.0;
    std::size_t seeds = 0;
    ProfileAccumulator profiles[std::size(kProfiles)];
    RunningMean scalars[std::size(kScalars)];
  };
  std::map<std::uint64_t, Accumulator> by_index;
  for (const auto& seed : seeds) {
    std::set<std::uint64_t> seen;
    for (const Sample& sample : seed) {
      if (!seen.insert(sample.index).second) continue;
      Accumulator& acc = by_index[sample.index];
      if (acc.seeds == 0) acc.time = sample.time;
      ++acc.seeds;
      for (std::size_t p = 0; p < std::size(kProfiles); ++p) {
        const auto& profile = profile_of(sample, kProfiles[p]);
        if (profile.empty() && is_optional(kProfiles[p])) continue;
        acc.profiles[p].add(profile, profile_name(kProfiles[p]), sample.index);
      }
      for (std::size_t s = 0; s < std::size(kScalars); ++s) {
        acc.scalars[s].add(scalar_of(sample, kScalars[s]));
      }
    }
  }
  std::vector<EnsembleSample> result;
  result.reserve(by_index.size());
  for (const auto& [index, acc] : by_index) {
    EnsembleSample e;
    e.index = index;
    e.time = acc.time;
    e.seeds = acc.seeds;
    for (std::size_t p = 0; p < std::size(kProfiles); ++p) {
      ProfileEstimate& slot = profile_field(e, kProfiles[p]);
      slot = acc.profiles[p].estimate();
      slot.count = is_optional(kProfiles[p]) ? acc.profiles[p].count() : acc.seeds;
    }
    for (std::size_t s = 0; s < std::size(kScalars); ++s) {
      scalar_field(e, kScalars[s]) = acc.scalars[s].estimate();
    }
    result.push_back(std::move(e));
  }
  return result;
}

std::vector<double> times_of(const std::vector<EnsembleSample>& ensemble) {
  std::vector<double> times;
  times.reserve(ensemble.size());
  for (const auto& e : ensemble) times.push_back(e.time);
  return times;
}

std::vector<double> times_of(const std::vector<Sample>& samples) {
  std::vector<double> times;
  times.reserve(samples.size());
  for (const auto& s : samples) times.push_back(s.time);
  return times;
}

std::vector<double> scalar_series(const std::vector<EnsembleSample>& ensemble,
                                  ScalarQuantity quantity) {
  std::vector<double> values;
  values.reserve(ensemble.size());
  for (const auto& e : ensemble) values.push_back(e.scalar(quantity).mean);
  return values;
}

std::vector<double> scalar_series(const std::vector<Sample>& samples, ScalarQuantity quantity) {
  std::vector<double> values;
  values.reserve(samples.size());
  for (const auto& s : samples) values.push_back(scalar_of(s, quantity));
  return values;
}

ProfileEstimate time_average_profile(const std::vector<EnsembleSample>& ensemble,
                                     ProfileQuantity quantity, const TimeWindow& window) {
  ProfileAccumulator acc;
  for (const auto& e : ensemble) {
    if (!window.contains(e.time)) continue;
    const auto& mean = e.profile(quantity).mean;
    if (mean.empty() && is_optional(quantity)) continue;
    acc.add(mean, profile_name(quantity), e.index);
  }
  if (acc.count() == 0) {
    throw std::invalid_argument("time_average_profile: no sample in the window [" +
                                std::to_string(window.t_start) + ", " +
                                std::to_string(window.t_end) + "]");
  }
  return acc.estimate();
}

ProfileEstimate time_average_profile(const std::vector<std::vector<Sample>>& seeds,
                                     ProfileQuantity quantity, const TimeWindow& window) {
  ProfileAccumulator over_seeds;
  std::size_t seed_count = 0;
  for (const auto& seed : seeds) {
    ProfileAccumulator over_time;
    for (const Sample& sample : seed) {
      if (!window.contains(sample.time)) continue;
      const auto& profile = profile_of(sample, quantity);
      if (profile.empty() && is_optional(quantity)) continue;
      over_time.add(profile, profile_name(quantity), sample.index);
    }
    if (over_time.count() == 0) continue;
    over_seeds.add(over_time.estimate().mean, profile_name(quantity), 0);
    ++seed_count;
  }
  if (seed_count == 0) {
    throw std::invalid_argument("time_average_profile: no seed has a sample in the window [" +
                                std::to_string(window.t_start) + ", " +
                                std::to_string(window.t_end) + "]");
  }
  ProfileEstimate result = over_seeds.estimate();
  result.count = seed_count;
  return result;
}

Estimate time_average_scalar(const std::vector<std::vector<Sample>>& seeds, ScalarQuantity quantity,
                             const TimeWindow& window) {
  RunningMean over_seeds;
  for (const auto& seed : seeds) {
    RunningMean over_time;
    for (const Sample& sample : seed) {
      if (window.contains(sample.time)) over_time.add(scalar_of(sample, quantity));
    }
    if (over_time.count() > 0) over_seeds.add(over_time.mean());
  }
  Estimate result = over_seeds.estimate();
  if (result.count == 0) {
    result.mean = std::numeric_limits<double>::quiet_NaN();
    result.standard_error = std::numeric_limits<double>::quiet_NaN();
  }
  return result;
}

}  // namespace shearflow::analysis
