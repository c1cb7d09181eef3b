#pragma once

#include <array>
#include <cstddef>
#include <vector>

// The Vogel-Fulcher form of the structural relaxation time, tau = tau_0 exp[A / (T - T_0)]
// (Ediger, Angell & Nagel, J. Phys. Chem. 100, 13200 (1996)), fitted to tau(T); the
// paper's T_g is the fit's T_0 (docs/REPRODUCTION.md).
namespace shearflow::analysis {

struct VogelFulcherFit {
  double tau_0 = 0.0;
  double A = 0.0;
  double T_0 = 0.0;
  double tau_0_error = 0.0;
  double A_error = 0.0;
  double T_0_error = 0.0;
  // Covariance of (ln tau_0, A, T_0), row-major, scaled as the errors are.
  std::array<double, 9> covariance{};
  double chi_square = 0.0;  // sum of squared weighted residuals of ln tau
  std::size_t points = 0;
  std::size_t iterations = 0;  // Levenberg-Marquardt steps taken
};

// Weighted least squares of ln tau = ln tau_0 + A / (T - T_0) over (ln tau_0, A, T_0),
// with sigma(ln tau) = tau_error / tau: a start from the best of a grid of T_0 in
// [0, min T) (for a fixed T_0 the form is a straight line in 1 / (T - T_0)), then
// Levenberg-Marquardt steps solved with Eigen's LDLT, T_0 kept below min T. Errors from
// the covariance (J^T W J)^-1, scaled by chi^2 / (n - 3) when that exceeds 1; tau_0's
// from ln tau_0's. Throws std::invalid_argument for fewer than 4 points, mismatched
// lengths, or a non-positive tau, tau_error or T.
VogelFulcherFit fit_vogel_fulcher(const std::vector<double>& T, const std::vector<double>& tau,
                                  const std::vector<double>& tau_error);

// tau of the fit at temperature T (infinite at and below T_0).
double vogel_fulcher_tau(const VogelFulcherFit& fit, double T);

// The temperature where the fit reaches tau, T_0 + A / ln(tau / tau_0), with its error
// from the covariance (NaN when tau <= tau_0).
struct FitTemperature {
  double T = 0.0;
  double T_error = 0.0;
};
FitTemperature vogel_fulcher_temperature(const VogelFulcherFit& fit, double tau);

}  // namespace shearflow::analysis
