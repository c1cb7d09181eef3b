#pragma once

#include <cstddef>
#include <vector>

#include "analysis/statistics.hpp"

// Power laws of the paper's t_l: Eq. (6), t_l - t_s = A (u - u_l)^beta (Fig. 4), and the
// log-log slope of t_l against 1/b_n (Fig. 5b).
namespace shearflow::analysis {

// Options of the Eq. (6) fit.
// - u_l is searched in [u_l_min, min u of the points used); default u_l_min = 0, since
//   u_l is a boundary speed. Points with t_l <= t_s (u below u_l, where the paper finds
//   t_l = t_s) cannot enter a log-space fit and are left out.
// - relative_weights: optional, one per point, e.g. ((t_l - t_s) / sigma_t_l)^2; empty
//   means unweighted least squares in log space.
struct PowerLawFitOptions {
  double u_l_min = 0.0;
  std::vector<double> relative_weights;
};

// Fitted A, u_l, beta. Errors are NaN here; fit_with_jackknife (linearization_table.hpp)
// fills them from the seed groups.
struct PowerLawFit {
  double A = 0.0;
  double u_l = 0.0;
  double beta = 0.0;
  double A_error = 0.0;
  double u_l_error = 0.0;
  double beta_error = 0.0;
  // The largest u_l the data allow at one standard deviation (u_l_upper_limit); NaN
  // until fit_with_jackknife fills it. When the best u_l sits at u_l_min (the paper's
  // u_l below the smallest u), every jackknife replicate may sit there too, so that
  // u_l_error is 0: this limit is then the measure of how well u_l is known.
  double u_l_upper = 0.0;
  double residual_sum_of_squares = 0.0;  // in log space, at the optimum
  std::size_t points = 0;                // points used (t_l > t_s)
  std::size_t resamples = 0;             // jackknife replicates that gave a fit
};

// Least squares of log(t_l - t_s) = log A + beta log(u - u_l) over (A, u_l, beta): for
// each trial u_l the best (log A, beta) is a straight-line fit, so the residual is
// profiled over u_l alone, scanned on a grid in log(min u - u_l) (u_l up to 1e-9 of the
// range below min u) and refined by golden-section search around the best grid point.
// Throws std::invalid_argument on mismatched lengths, fewer than 3 points with
// t_l > t_s, or u_l_min not below the smallest u used.
PowerLawFit fit_linearization_power_law(const std::vector<double>& u,
                                        const std::vector<double>& t_l, double t_s,
                                        const PowerLawFitOptions& options = {});

// The upper end of u_l's one-standard-deviation interval: the weighted chi^2 of Eq. (6)
// in log space, chi^2(u_l) = sum_i w_i [log(t_l,i - t_s) - log A - beta log(u_i - u_l)]^2
// with w_i = ((t_l,i - t_s) / sigma_i)^2 and (A, beta) refit at each u_l, scanned from
// its minimum upward; the limit is where chi^2 first exceeds its minimum by 1 (by
// chi^2_min / dof when that is above 1, so that scatter beyond the errors widens it), or
// the smallest u when it never does. Points as in fit_linearization_power_law; NaN with
// fewer than 3 usable points or an error that is not positive and finite.
double u_l_upper_limit(const std::vector<double>& u, const std::vector<double>& t_l,
                       const std::vector<double>& t_l_error, double t_s, double u_l_min = 0.0);

// Slope of log y against log x (Fig. 5b: x = 1/b_n, y = t_l; the paper finds 0.14) with
// its standard error from the residual scatter; with y_error given, points are weighted
// by (y / y_error)^2. Throws std::invalid_argument on non-positive values or < 2 points.
LinearFit log_log_slope(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& y_error = {});

}  // namespace shearflow::analysis
