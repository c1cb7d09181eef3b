#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "analysis/nonlinearity.hpp"
#include "analysis/power_law_fit.hpp"
#include "sample.hpp"

// The t_l(u) table of one (phi, b_n, omega) with the Eq. (6) fit, and their errors from
// a bootstrap over seeds (Fig. 4).
namespace shearflow::analysis {

// All seeds so far of one boundary velocity u, and how Delta(t) is measured there (the
// reference window depends on u since t_l does).
struct LinearizationRun {
  double u = 0.0;
  std::vector<std::vector<Sample>> seeds;
  NonlinearityOptions nonlinearity;
};

// Bootstrap choices: 200 resamples by default (errors of errors ~5%); the generator is
// std::mt19937_64 (fully specified by the standard) so a seed fixes every resample.
struct LinearizationTableOptions {
  double threshold = 0.05;
  std::size_t resamples = 200;
  std::uint64_t rng_seed = 20060301;
  PowerLawFitOptions fit;
};

struct LinearizationRow {
  double u = 0.0;
  std::size_t seeds = 0;
  // From the ensemble of all seeds; nullopt: not reached, or too near its reference
  // window to be resolved (Unresolved::ReferenceWindow: the reference still evolves).
  std::optional<double> t_l;
  double t_l_error = 0.0;         // bootstrap standard deviation (NaN if < 2 resamples reached)
  double reached_fraction = 0.0;  // share of resamples in which t_l was reached
};

struct LinearizationTable {
  double t_s = 0.0;
  std::vector<LinearizationRow> rows;  // in the order of the runs
  // Eq. (6) fit of the rows with t_l reached; errors from refitting each resample.
  // nullopt when fewer than 3 rows have t_l > t_s.
  std::optional<PowerLawFit> fit;
};

// t_l per u from the ensemble of all its seeds, and the Eq. (6) fit; each bootstrap
// resample draws, for every u independently, as many seeds as it has with replacement,
// recomputes the ensemble, Delta(t), t_l and refits. Runs without seeds give a row with
// t_l not reached. Throws std::invalid_argument on inconsistent samples.
LinearizationTable linearization_table(const std::vector<LinearizationRun>& runs, double t_s,
                                       const LinearizationTableOptions& options = {});

}  // namespace shearflow::analysis
