#pragma once

#include <cstddef>
#include <vector>

// Statistics shared by the analysis functions: estimates with standard errors,
// running means, time windows, batch means for correlated series, linear fits.
namespace shearflow::analysis {

// A mean with its standard error and the number of values it rests on.
// standard_error is NaN when count < 2 (undefined from one value).
struct Estimate {
  double mean = 0.0;
  double standard_error = 0.0;
  std::size_t count = 0;
};

// Per-bin means with standard errors; count is the number of seeds (or samples).
struct ProfileEstimate {
  std::vector<double> mean;
  std::vector<double> standard_error;
  std::size_t count = 0;
};

// Welford's running mean and variance: numerically stable, updated one value at a
// time, so projections can fold samples in as they arrive.
class RunningMean {
 public:
  void add(double value);
  std::size_t count() const { return count_; }
  double mean() const { return mean_; }
  double variance() const;        // sample variance (n - 1); NaN when count < 2
  double standard_error() const;  // sqrt(variance / n); NaN when count < 2
  Estimate estimate() const { return {mean(), standard_error(), count()}; }

 private:
  std::size_t count_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
};

// Mean and standard error of independent values.
Estimate mean_with_error(const std::vector<double>& values);
// The same per bin for profiles of one length (e.g. each seed's time average); count is
// the number of profiles; empty for none. Throws std::invalid_argument on unequal lengths.
ProfileEstimate profile_mean_with_error(const std::vector<std::vector<double>>& profiles);

// Closed time interval [t_start, t_end].
struct TimeWindow {
  double t_start = 0.0;
  double t_end = 0.0;
  bool contains(double t) const { return t >= t_start && t <= t_end; }
};

// The window holding the last `fraction` of the given (ascending) sample times, at
// least one sample. Throws std::invalid_argument on empty times or fraction not in (0, 1].
TimeWindow late_window(const std::vector<double>& times, double fraction);

// Standard error of the mean of a correlated series by batch means: the series is cut
// into batch_count contiguous batches of equal length (the earliest remainder samples
// are left out of the batches) and the scatter of the batch means gives the error.
// batch_count = 0 chooses floor(sqrt(n)) batches, i.e. batches about sqrt(n) long, long
// compared with the correlation time for n >> tau^2. NaN when fewer than 2 batches fit.
double batch_means_standard_error(const std::vector<double>& values, std::size_t batch_count = 0);

// Time average of a series over a window, all samples in it weighted equally, with its
// batch-means standard error (see above) and the number of samples in the window.
// Throws std::invalid_argument when time and values differ in length.
Estimate time_average(const std::vector<double>& time, const std::vector<double>& values,
                      const TimeWindow& window, std::size_t batch_count = 0);

// Straight-line fit y = intercept + slope x by ordinary (or weighted, weights = 1/sigma^2)
// least squares, with standard errors from the residual scatter (NaN when n = 2).
struct LinearFit {
  double slope = 0.0;
  double intercept = 0.0;
  double slope_error = 0.0;
  double intercept_error = 0.0;
  double residual_sum_of_squares = 0.0;  // weighted when weights are given
  std::size_t points = 0;
};
// Throws std::invalid_argument for fewer than 2 points, mismatched lengths or all x equal.
LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& weights = {});

// The least-squares line through (x, y) pairs folded in one at a time (Welford-style
// co-moments about the running means), so a projection can keep it as samples arrive;
// fit() gives what fit_line gives for the same pairs (unweighted).
struct RunningLine {
  std::size_t count = 0;
  double mean_x = 0.0;
  double mean_y = 0.0;
  double m_xx = 0.0;  // sum (x - mean_x)^2
  double m_xy = 0.0;  // sum (x - mean_x)(y - mean_y)
  double m_yy = 0.0;  // sum (y - mean_y)^2
  void add(double x, double y);
  // Throws std::invalid_argument for fewer than 2 points or all x equal.
  LinearFit fit() const;
};

// Fit y = slope x through the origin by ordinary (or weighted, weights = 1/sigma^2) least
// squares, with the slope's standard error from the residual scatter (weights taken as
// relative, as in fit_line; NaN when n = 1).
// Throws std::invalid_argument on empty or mismatched input, a negative weight or all
// (weighted) x zero.
LinearFit fit_line_through_origin(const std::vector<double>& x, const std::vector<double>& y,
                                  const std::vector<double>& weights = {});

// Delete-one-group jackknife standard error of an estimate from its replicates, replicate
// g computed with group g left out: sqrt((G - 1) / G sum_g (x_g - mean)^2); NaN with
// fewer than 2 replicates.
double jackknife_error(const std::vector<double>& replicates);

}  // namespace shearflow::analysis
