#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "simulation.hpp"
#include "spec.hpp"

// The small Couette cell the Couette tests share, and helpers to run it.
namespace shearflow::testing {

// R_1 = 4, R_2 = 12 (about 500 disks), the inner ring at Omega = 0.05 (speed 0.2).
inline ExperimentSpec small_couette_cell(double t_end, double b_t = 0.0) {
  ExperimentSpec spec;
  spec.geometry = Geometry::Couette;
  spec.phi = 0.845;
  spec.seed = 7;
  spec.R_1 = 4.0;
  spec.R_2 = 12.0;
  spec.Omega = 0.05;
  spec.b_t = b_t;
  spec.dt = 0.04;
  spec.t_end = t_end;
  spec.sample_interval = 2.0;
  spec.bin_height = 2.0;
  return spec;
}

// The samples of up to `max_steps` further steps.
inline std::vector<Sample> collect(Simulation& simulation, std::uint64_t max_steps = UINT64_MAX) {
  std::vector<Sample> samples;
  simulation.advance(max_steps, [&](const Sample& s) { samples.push_back(s); });
  return samples;
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace shearflow::testing
