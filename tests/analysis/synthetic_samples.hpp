#pragma once

// Synthetic samples with known answers for the analysis tests.

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "sample.hpp"

namespace shearflow::analysis::testing {

// Bin centres in units of L_y: eta_b = (b + 1/2) / bins.
inline double bin_centre(std::size_t b, std::size_t bins) {
  return (static_cast<double>(b) + 0.5) / static_cast<double>(bins);
}

// A velocity profile relaxing to linear at rate 1/tau:
// v_x(eta, t) = u eta [1 - D0 exp(-t / tau) (1 - eta^2)], so
// Delta(eta, t) = D0 exp(-t / tau) (1 - eta^2) once the reference is u eta.
inline Sample relaxing_sample(std::uint64_t index, double time, double u, double tau, double D0,
                              std::size_t bins) {
  Sample s;
  s.index = index;
  s.time = time;
  for (std::size_t b = 0; b < bins; ++b) {
    const double eta = bin_centre(b, bins);
    s.v_x.push_back(u * eta * (1.0 - D0 * std::exp(-time / tau) * (1.0 - eta * eta)));
    s.v_y.push_back(0.0);
    s.dvy2.push_back(0.0);
    s.phi.push_back(0.9);
  }
  return s;
}

// One seed of relaxing samples every interval up to t_end, with multiplicative white
// noise of relative size noise on v_x (drawn from the given generator).
inline std::vector<Sample> relaxing_seed(double u, double tau, double D0, std::size_t bins,
                                         double interval, double t_end, double noise,
                                         std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Sample> seed;
  const auto samples = static_cast<std::uint64_t>(std::floor(t_end / interval + 1e-9));
  for (std::uint64_t index = 0; index < samples; ++index) {
    const double t = interval * static_cast<double>(index + 1);
    Sample s = relaxing_sample(index, t, u, tau, D0, bins);
    if (noise > 0.0) {
      for (double& v : s.v_x) v *= 1.0 + noise * gauss(rng);
    }
    seed.push_back(std::move(s));
  }
  return seed;
}

// Mean of (1 - eta^2) over the central bins, the spatial factor of <Delta>_y above.
inline double central_shape_factor(std::size_t bins, std::size_t excluded) {
  double sum = 0.0;
  for (std::size_t b = excluded; b < bins - excluded; ++b) {
    const double eta = bin_centre(b, bins);
    sum += 1.0 - eta * eta;
  }
  return sum / static_cast<double>(bins - 2 * excluded);
}

}  // namespace shearflow::analysis::testing
