#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "analysis/nonlinearity.hpp"
#include "analysis/power_law_fit.hpp"
#include "analysis/seed_groups.hpp"

// The t_l(u) table of one (phi, b_n, omega) with the Eq. (6) fit (Fig. 4), their errors
// from the delete-one-group jackknife over seed groups (GroupedProfileSeries), and the
// shape of a steady profile against the linear one (Delta T_0, Fig. 12).
namespace shearflow::analysis {

// How Delta(t) and t_l are measured at one point.
struct LinearizationOptions {
  NonlinearityOptions nonlinearity;
  double threshold = 0.05;
  bool linear_reference = false;  // against u y / L_y at the bin centres, not the late window
};

// <Delta(t)>_y of a series and its t_l; both unset for an empty series or where Delta is
// undefined (e.g. a zero reference profile at u = 0).
struct NonlinearityResult {
  std::optional<NonlinearityCurve> curve;
  std::optional<double> t_l;
};
NonlinearityResult nonlinearity_of(const ProfileSeries& series, const LinearizationOptions& options,
                                   double u);

// t_l of one point from all its seeds, with its jackknife error and checks.
struct LinearizationEstimate {
  std::int64_t seeds = 0;
  std::optional<double> t_l;
  double t_l_error = 0.0;         // jackknife over the groups whose replicate reached t_l; NaN < 2
  double reached_fraction = 0.0;  // share of replicates that reached t_l; NaN with < 2 groups
  // Expected <Delta>_y of a linear profile with this ensemble's (jackknife) errors, at t_l
  // (or the last sample): near the threshold, t_l was set by the noise (an upper bound).
  double noise_floor = 0.0;
  // <Delta>_y of the reference window's second half against its first (NonlinearityCurve).
  double reference_drift = 0.0;
  // Why t_l stays out of the fit (empty: resolved, see linearization_checks), and for a
  // reference window too near t_l the run end that would resolve it.
  std::vector<Unresolved> unresolved;
  std::optional<double> t_end_needed;
  std::map<std::size_t, std::optional<double>> replicates;  // t_l by left-out group
  bool resolved() const { return unresolved.empty(); }
};

// The estimate of one point with boundary speed u from its grouped v_x sums (times at the
// midpoints of their sample intervals, `sample_interval` apart).
LinearizationEstimate linearization_estimate(const GroupedProfileSeries& v_x,
                                             const LinearizationOptions& options, double u,
                                             double sample_interval);

// The Eq. (6) fit of the resolved rows with t_l > t_s, and its jackknife errors: replicate
// g refits with group g left out at every u (a row without that replicate keeps its t_l).
// nullopt with fewer than 3 such rows or when the fit fails.
std::optional<PowerLawFit> fit_with_jackknife(const std::vector<double>& u,
                                              const std::vector<LinearizationEstimate>& rows,
                                              double t_s);

// A steady profile's shape against the linear profile u y / L_y: <Delta>_y and its noise
// floor from the per-bin standard errors; `nonlinear` unset for u = 0, too few bins, or
// a floor at or above half the threshold (not resolved).
struct SteadyShape {
  double nonlinearity = 0.0;
  double noise_floor = 0.0;
  std::optional<bool> nonlinear;
};
SteadyShape steady_shape(const ProfileEstimate& v_x, double u, double threshold,
                         std::size_t excluded_bins);

}  // namespace shearflow::analysis
