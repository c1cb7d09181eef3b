#include "analysis/power_law_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kGridPoints = 400;
constexpr double kClosestApproach = 1e-9;  // smallest (min u - u_l) / (min u - u_l_min)

struct LogData {
  std::vector<double> u, y, w;  // u, log(t_l - t_s), weights
  double u_min = 0.0;
};

// Best straight line at a given u_l; returns its residual sum of squares.
LinearFit line_at(const LogData& data, double u_l) {
  std::vector<double> x(data.u.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::log(data.u[i] - u_l);
  return fit_line(x, data.y, data.w);
}

}  // namespace

PowerLawFit fit_linearization_power_law(const std::vector<double>& u,
                                        const std::vector<double>& t_l, double t_s,
                                        const PowerLawFitOptions& options) {
  if (u.size() != t_l.size()) {
    throw std::invalid_argument("power-law fit: " + std::to_string(u.size()) + " u values but " +
                                std::to_string(t_l.size()) + " t_l values");
  }
  if (!options.relative_weights.empty() && options.relative_weights.size() != u.size()) {
    throw std::invalid_argument("power-law fit: relative_weights has " +
                                std::to_string(options.relative_weights.size()) +
                                " entries, expected " + std::to_string(u.size()));
  }
  LogData data;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (!(t_l[i] > t_s) || !std::isfinite(t_l[i]) || !std::isfinite(u[i])) continue;
    data.u.push_back(u[i]);
    data.y.push_back(std::log(t_l[i] - t_s));
    data.w.push_back(options.relative_weights.empty() ? 1.0 : options.relative_weights[i]);
  }
  if (data.u.size() < 3) {
    throw std::invalid_argument("power-law fit: needs at least 3 points with t_l > t_s = " +
                                std::to_string(t_s) + ", got " + std::to_string(data.u.size()));
  }
  data.u_min = *std::min_element(data.u.begin(), data.u.end());
  if (!(options.u_l_min < data.u_min)) {
    throw std::invalid_argument("power-law fit: u_l_min = " + std::to_string(options.u_l_min) +
                                " is not below the smallest u = " + std::to_string(data.u_min));
  }
  // s = log(u_min - u_l): from the widest gap down to kClosestApproach of it.
  const double s_high = std::log(data.u_min - options.u_l_min);
  const double s_low = s_high + std::log(kClosestApproach);
  auto u_l_of = [&](double s) { return std::max(options.u_l_min, data.u_min - std::exp(s)); };
  auto rss_of = [&](double s) { return line_at(data, u_l_of(s)).residual_sum_of_squares; };

  std::size_t best = 0;
  double best_rss = std::numeric_limits<double>::infinity();
  const double step = (s_high - s_low) / static_cast<double>(kGridPoints - 1);
  for (std::size_t i = 0; i < kGridPoints; ++i) {
    const double rss = rss_of(s_low + step * static_cast<double>(i));
    if (rss < best_rss) {
      best_rss = rss;
      best = i;
    }
  }
  // Golden-section refinement on the two grid cells around the best point.
  double a = s_low + step * static_cast<double>(best == 0 ? 0 : best - 1);
  double b = s_low + step * static_cast<double>(std::min(best + 1, kGridPoints - 1));
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = b - inv_phi * (b - a), d = a + inv_phi * (b - a);
  double fc = rss_of(c), fd = rss_of(d);
  for (int iter = 0; iter < 100 && (b - a) > 1e-12 * (1.0 + std::abs(a)); ++iter) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - inv_phi * (b - a);
      fc = rss_of(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + inv_phi * (b - a);
      fd = rss_of(d);
    }
  }
  double s_best = 0.5 * (a + b);
  if (rss_of(s_best) > best_rss) s_best = s_low + step * static_cast<double>(best);

  const double u_l = u_l_of(s_best);
  const LinearFit line = line_at(data, u_l);
  PowerLawFit fit;
  fit.u_l = u_l;
  fit.beta = line.slope;
  fit.A = std::exp(line.intercept);
  fit.residual_sum_of_squares = line.residual_sum_of_squares;
  fit.points = data.u.size();
  fit.A_error = fit.u_l_error = fit.beta_error = fit.u_l_upper = kNaN;
  return fit;
}

double u_l_upper_limit(const std::vector<double>& u, const std::vector<double>& t_l,
                       const std::vector<double>& t_l_error, double t_s, double u_l_min) {
  if (u.size() != t_l.size() || u.size() != t_l_error.size()) {
    throw std::invalid_argument("u_l_upper_limit: u, t_l and t_l_error differ in length");
  }
  LogData data;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (!(t_l[i] > t_s) || !std::isfinite(t_l[i]) || !std::isfinite(u[i])) continue;
    if (!(t_l_error[i] > 0.0) || !std::isfinite(t_l_error[i])) return kNaN;
    const double relative = t_l_error[i] / (t_l[i] - t_s);  // sigma of log(t_l - t_s)
    data.u.push_back(u[i]);
    data.y.push_back(std::log(t_l[i] - t_s));
    data.w.push_back(1.0 / (relative * relative));
  }
  if (data.u.size() < 3) return kNaN;
  data.u_min = *std::min_element(data.u.begin(), data.u.end());
  if (!(u_l_min < data.u_min)) return kNaN;
  // chi^2 on a grid linear in u_l (the limit is read off it; a grid step is 1/4000 of the
  // range), from u_l_min up to kClosestApproach short of the smallest u.
  constexpr std::size_t kSteps = 4000;
  const double span = (data.u_min - u_l_min) * (1.0 - kClosestApproach);
  std::vector<double> chi2(kSteps + 1);
  for (std::size_t i = 0; i <= kSteps; ++i) {
    const double u_l = u_l_min + span * static_cast<double>(i) / kSteps;
    chi2[i] = line_at(data, u_l).residual_sum_of_squares;
  }
  const auto best = std::min_element(chi2.begin(), chi2.end());
  const double dof = static_cast<double>(data.u.size()) - 3.0;
  const double scale = dof > 0.0 ? std::max(1.0, *best / dof) : 1.0;
  for (auto it = best; it != chi2.end(); ++it) {
    if (*it > *best + scale) {
      return u_l_min + span * static_cast<double>(it - chi2.begin()) / kSteps;
    }
  }
  return data.u_min;
}

LinearFit log_log_slope(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& y_error) {
  if (x.size() != y.size() || (!y_error.empty() && y_error.size() != y.size())) {
    throw std::invalid_argument("log_log_slope: x, y and y_error differ in length");
  }
  std::vector<double> log_x(x.size()), log_y(y.size()), weights;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0.0) || !(y[i] > 0.0)) {
      throw std::invalid_argument("log_log_slope: point " + std::to_string(i) + " (" +
                                  std::to_string(x[i]) + ", " + std::to_string(y[i]) +
                                  ") is not positive");
    }
    log_x[i] = std::log(x[i]);
    log_y[i] = std::log(y[i]);
    if (!y_error.empty()) {
      if (!(y_error[i] > 0.0)) {
        throw std::invalid_argument("log_log_slope: y_error[" + std::to_string(i) +
                                    "] = " + std::to_string(y_error[i]) + " is not positive");
      }
      weights.push_back((y[i] / y_error[i]) * (y[i] / y_error[i]));
    }
  }
  return fit_line(log_x, log_y, weights);
}

}  // namespace shearflow::analysis
