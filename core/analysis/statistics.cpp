#include "analysis/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

void RunningMean::add(double value) {
  ++count_;
  const double delta = value - mean_;
  mean_ += delta / static_cast<double>(count_);
  m2_ += delta * (value - mean_);
}

double RunningMean::variance() const {
  if (count_ < 2) return kNaN;
  return m2_ / static_cast<double>(count_ - 1);
}

double RunningMean::standard_error() const {
  if (count_ < 2) return kNaN;
  return std::sqrt(variance() / static_cast<double>(count_));
}

Estimate mean_with_error(const std::vector<double>& values) {
  RunningMean running;
  for (double v : values) running.add(v);
  return running.estimate();
}

ProfileEstimate profile_mean_with_error(const std::vector<std::vector<double>>& profiles) {
  ProfileEstimate estimate;
  if (profiles.empty()) return estimate;
  std::vector<RunningMean> bins(profiles.front().size());
  for (const auto& profile : profiles) {
    if (profile.size() != bins.size()) {
      throw std::invalid_argument("profile_mean_with_error: a profile of " +
                                  std::to_string(profile.size()) + " bins among profiles of " +
                                  std::to_string(bins.size()));
    }
    for (std::size_t b = 0; b < bins.size(); ++b) bins[b].add(profile[b]);
  }
  for (const auto& bin : bins) {
    estimate.mean.push_back(bin.mean());
    estimate.standard_error.push_back(bin.standard_error());
  }
  estimate.count = profiles.size();
  return estimate;
}

TimeWindow late_window(const std::vector<double>& times, double fraction) {
  if (times.empty()) throw std::invalid_argument("late_window: no sample times");
  if (!(fraction > 0.0 && fraction <= 1.0)) {
    throw std::invalid_argument("late_window: fraction must be in (0, 1], got " +
                                std::to_string(fraction));
  }
  const std::size_t n = times.size();
  auto keep = static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(n)));
  if (keep < 1) keep = 1;
  if (keep > n) keep = n;
  return {times[n - keep], times[n - 1]};
}

double batch_means_standard_error(const std::vector<double>& values, std::size_t batch_count) {
  const std::size_t n = values.size();
  if (batch_count == 0) batch_count = static_cast<std::size_t>(std::sqrt(static_cast<double>(n)));
  if (batch_count < 2 || n < batch_count) return kNaN;
  const std::size_t batch_length = n / batch_count;
  const std::size_t first = n - batch_length * batch_count;
  RunningMean batch_means;
  for (std::size_t b = 0; b < batch_count; ++b) {
    double sum = 0.0;
    for (std::size_t i = 0; i < batch_length; ++i) sum += values[first + b * batch_length + i];
    batch_means.add(sum / static_cast<double>(batch_length));
  }
  return batch_means.standard_error();
}

Estimate time_average(const std::vector<double>& time, const std::vector<double>& values,
                      const TimeWindow& window, std::size_t batch_count) {
  if (time.size() != values.size()) {
    throw std::invalid_argument("time_average: " + std::to_string(time.size()) + " times but " +
                                std::to_string(values.size()) + " values");
  }
  std::vector<double> inside;
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (window.contains(time[i])) inside.push_back(values[i]);
  }
  Estimate result;
  result.count = inside.size();
  if (inside.empty()) {
    result.mean = kNaN;
    result.standard_error = kNaN;
    return result;
  }
  double sum = 0.0;
  for (double v : inside) sum += v;
  result.mean = sum / static_cast<double>(inside.size());
  result.standard_error = batch_means_standard_error(inside, batch_count);
  return result;
}

void RunningLine::add(double x, double y) {
  ++count;
  const double n = static_cast<double>(count);
  const double dx = x - mean_x;
  const double dy = y - mean_y;
  mean_x += dx / n;
  mean_y += dy / n;
  m_xx += dx * (x - mean_x);
  m_xy += dx * (y - mean_y);
  m_yy += dy * (y - mean_y);
}

LinearFit RunningLine::fit() const {
  if (count < 2) {
    throw std::invalid_argument("RunningLine: needs at least 2 points, got " +
                                std::to_string(count));
  }
  if (!(m_xx > 0.0)) throw std::invalid_argument("RunningLine: all x values are equal");
  LinearFit fit;
  fit.points = count;
  fit.slope = m_xy / m_xx;
  fit.intercept = mean_y - fit.slope * mean_x;
  // sum of squared residuals of the least-squares line = m_yy - m_xy^2 / m_xx
  fit.residual_sum_of_squares = std::max(0.0, m_yy - m_xy * fit.slope);
  if (count > 2) {
    const double s2 = fit.residual_sum_of_squares / static_cast<double>(count - 2);
    fit.slope_error = std::sqrt(s2 / m_xx);
    fit.intercept_error =
        std::sqrt(s2 * (1.0 / static_cast<double>(count) + mean_x * mean_x / m_xx));
  } else {
    fit.slope_error = kNaN;
    fit.intercept_error = kNaN;
  }
  return fit;
}

LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& weights) {
  const std::size_t n = x.size();
  if (y.size() != n || (!weights.empty() && weights.size() != n)) {
    throw std::invalid_argument("fit_line: x, y and weights differ in length");
  }
  if (n < 2)
    throw std::invalid_argument("fit_line: needs at least 2 points, got " + std::to_string(n));
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    sw += w;
    sx += w * x[i];
    sy += w * y[i];
  }
  const double x_mean = sx / sw;
  const double y_mean = sy / sw;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    sxx += w * (x[i] - x_mean) * (x[i] - x_mean);
    sxy += w * (x[i] - x_mean) * (y[i] - y_mean);
  }
  if (!(sxx > 0.0)) throw std::invalid_argument("fit_line: all x values are equal");
  LinearFit fit;
  fit.points = n;
  fit.slope = sxy / sxx;
  fit.intercept = y_mean - fit.slope * x_mean;
  double rss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const double r = y[i] - fit.intercept - fit.slope * x[i];
    rss += w * r * r;
  }
  fit.residual_sum_of_squares = rss;
  if (n > 2) {
    // Residual variance per unit weight (weights taken as relative, not absolute).
    const double s2 = rss / static_cast<double>(n - 2);
    fit.slope_error = std::sqrt(s2 / sxx);
    fit.intercept_error = std::sqrt(s2 * (1.0 / sw + x_mean * x_mean / sxx));
  } else {
    fit.slope_error = kNaN;
    fit.intercept_error = kNaN;
  }
  return fit;
}

LinearFit fit_line_through_origin(const std::vector<double>& x, const std::vector<double>& y,
                                  const std::vector<double>& weights) {
  const std::size_t n = x.size();
  if (y.size() != n || (!weights.empty() && weights.size() != n)) {
    throw std::invalid_argument("fit_line_through_origin: x, y and weights differ in length");
  }
  if (n == 0) throw std::invalid_argument("fit_line_through_origin: no points");
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!(w >= 0.0)) {
      throw std::invalid_argument("fit_line_through_origin: weight " + std::to_string(i) + " = " +
                                  std::to_string(w) + " is negative");
    }
    sxx += w * x[i] * x[i];
    sxy += w * x[i] * y[i];
  }
  if (!(sxx > 0.0)) throw std::invalid_argument("fit_line_through_origin: all x values are zero");
  LinearFit fit;
  fit.points = n;
  fit.slope = sxy / sxx;
  double rss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const double r = y[i] - fit.slope * x[i];
    rss += w * r * r;
  }
  fit.residual_sum_of_squares = rss;
  fit.slope_error = n > 1 ? std::sqrt(rss / static_cast<double>(n - 1) / sxx) : kNaN;
  return fit;
}

double jackknife_error(const std::vector<double>& replicates) {
  if (replicates.size() < 2) return kNaN;
  const double g = static_cast<double>(replicates.size());
  double mean = 0.0;
  for (double x : replicates) mean += x;
  mean /= g;
  double squares = 0.0;
  for (double x : replicates) squares += (x - mean) * (x - mean);
  return std::sqrt((g - 1.0) / g * squares);
}

}  // namespace shearflow::analysis
