#include "analysis/vogel_fulcher_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "analysis/statistics.hpp"

namespace shearflow::analysis {
namespace {

struct Data {
  Eigen::VectorXd T, y, w;  // y = ln tau, w = 1 / sigma(ln tau)^2
};

double chi_square(const Data& d, const Eigen::Vector3d& p) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < d.T.size(); ++i) {
    const double r = d.y(i) - (p(0) + p(1) / (d.T(i) - p(2)));
    sum += d.w(i) * r * r;
  }
  return sum;
}

// J^T W J and J^T W r at parameters p = (ln tau_0, A, T_0).
void normal_equations(const Data& d, const Eigen::Vector3d& p, Eigen::Matrix3d& jtj,
                      Eigen::Vector3d& jtr) {
  jtj.setZero();
  jtr.setZero();
  for (Eigen::Index i = 0; i < d.T.size(); ++i) {
    const double inverse = 1.0 / (d.T(i) - p(2));
    const Eigen::Vector3d gradient(1.0, inverse, p(1) * inverse * inverse);
    const double r = d.y(i) - (p(0) + p(1) * inverse);
    jtj += d.w(i) * gradient * gradient.transpose();
    jtr += d.w(i) * r * gradient;
  }
}

}  // namespace

VogelFulcherFit fit_vogel_fulcher(const std::vector<double>& T, const std::vector<double>& tau,
                                  const std::vector<double>& tau_error) {
  if (T.size() != tau.size() || T.size() != tau_error.size()) {
    throw std::invalid_argument("Vogel-Fulcher fit: " + std::to_string(T.size()) +
                                " temperatures, " + std::to_string(tau.size()) + " tau and " +
                                std::to_string(tau_error.size()) + " errors");
  }
  if (T.size() < 4) {
    throw std::invalid_argument("Vogel-Fulcher fit: needs at least 4 points, got " +
                                std::to_string(T.size()));
  }
  const auto n = static_cast<Eigen::Index>(T.size());
  Data d{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!(T[k] > 0.0) || !(tau[k] > 0.0) || !(tau_error[k] > 0.0)) {
      throw std::invalid_argument(
          "Vogel-Fulcher fit: point " + std::to_string(k) + " has T = " + std::to_string(T[k]) +
          ", tau = " + std::to_string(tau[k]) + ", tau_error = " + std::to_string(tau_error[k]) +
          " (all must be positive)");
    }
    d.T(i) = T[k];
    d.y(i) = std::log(tau[k]);
    const double sigma = tau_error[k] / tau[k];
    d.w(i) = 1.0 / (sigma * sigma);
  }
  const double t_min = d.T.minCoeff();

  // Start: for each T_0 on a grid, the weighted straight line in x = 1 / (T - T_0).
  Eigen::Vector3d best(0.0, 0.0, 0.0);
  double best_chi = std::numeric_limits<double>::infinity();
  constexpr int kGrid = 400;
  for (int g = 0; g < kGrid; ++g) {
    const double t0 = t_min * g / kGrid;
    std::vector<double> x(T.size()), y(T.size()), w(T.size());
    for (std::size_t i = 0; i < T.size(); ++i) {
      x[i] = 1.0 / (T[i] - t0);
      y[i] = d.y(static_cast<Eigen::Index>(i));
      w[i] = d.w(static_cast<Eigen::Index>(i));
    }
    const LinearFit line = fit_line(x, y, w);
    const Eigen::Vector3d p(line.intercept, line.slope, t0);
    const double chi = chi_square(d, p);
    if (chi < best_chi) {
      best_chi = chi;
      best = p;
    }
  }

  // Levenberg-Marquardt from there (Marquardt's scaling of the diagonal).
  Eigen::Vector3d p = best;
  double chi = best_chi;
  double lambda = 1e-3;
  VogelFulcherFit fit;
  for (int iteration = 0; iteration < 200; ++iteration) {
    Eigen::Matrix3d jtj;
    Eigen::Vector3d jtr;
    normal_equations(d, p, jtj, jtr);
    bool improved = false;
    while (lambda < 1e12) {
      Eigen::Matrix3d damped = jtj;
      damped.diagonal() *= 1.0 + lambda;
      const Eigen::Vector3d step = damped.ldlt().solve(jtr);
      const Eigen::Vector3d trial = p + step;
      if (trial(2) < t_min && std::isfinite(step.norm())) {
        const double trial_chi = chi_square(d, trial);
        if (trial_chi < chi) {
          improved = chi - trial_chi > 1e-14 * (1.0 + chi);
          p = trial;
          chi = trial_chi;
          lambda = std::max(lambda / 10.0, 1e-12);
          break;
        }
      }
      lambda *= 10.0;
    }
    ++fit.iterations;
    if (!improved) break;
  }

  Eigen::Matrix3d jtj;
  Eigen::Vector3d jtr;
  normal_equations(d, p, jtj, jtr);
  Eigen::Matrix3d covariance = jtj.ldlt().solve(Eigen::Matrix3d::Identity());
  const double dof = static_cast<double>(n - 3);
  if (dof > 0.0 && chi / dof > 1.0) covariance *= chi / dof;
  fit.tau_0 = std::exp(p(0));
  fit.A = p(1);
  fit.T_0 = p(2);
  fit.tau_0_error = fit.tau_0 * std::sqrt(std::max(0.0, covariance(0, 0)));
  fit.A_error = std::sqrt(std::max(0.0, covariance(1, 1)));
  fit.T_0_error = std::sqrt(std::max(0.0, covariance(2, 2)));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      fit.covariance[static_cast<std::size_t>(3 * r + c)] = covariance(r, c);
  }
  fit.chi_square = chi;
  fit.points = T.size();
  return fit;
}

double vogel_fulcher_tau(const VogelFulcherFit& fit, double T) {
  if (T <= fit.T_0) return std::numeric_limits<double>::infinity();
  return fit.tau_0 * std::exp(fit.A / (T - fit.T_0));
}

FitTemperature vogel_fulcher_temperature(const VogelFulcherFit& fit, double tau) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double L = std::log(tau / fit.tau_0);
  if (!(L > 0.0)) return {nan, nan};
  const double T = fit.T_0 + fit.A / L;
  // Gradient in (ln tau_0, A, T_0).
  const double g[3] = {fit.A / (L * L), 1.0 / L, 1.0};
  double variance = 0.0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      variance += g[r] * fit.covariance[static_cast<std::size_t>(3 * r + c)] * g[c];
  }
  return {T, std::sqrt(std::max(0.0, variance))};
}

}  // namespace shearflow::analysis
