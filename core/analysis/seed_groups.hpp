#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <set>
#include <vector>

// Ensemble means and errors from sums over seeds, and the delete-one-group jackknife
// replicates of a profile series whose sums are kept per group of seeds (the server's
// aggregate projections keep seed mod kSeedGroups).
namespace shearflow::analysis {

// Mean of `count` values from their sum; NaN when count is 0.
double mean_from_sums(double sum, double count);
// Standard error of that mean from the sum and the sum of squares (sample variance,
// n - 1); NaN when count < 2. Negative variances from rounding are taken as 0.
double standard_error_from_sums(double sum, double squares, double count);

// The sums of one profile over seeds at one sample time, kept per seed group.
struct GroupedProfileSums {
  std::int64_t index = 0;
  double time = 0.0;
  std::vector<double> counts;  // seeds per group
  std::vector<double> sums;    // groups x bins, group-major
};

// Ensemble-mean profiles against time (the times at which some seed is counted).
struct ProfileSeries {
  std::vector<double> time;
  std::vector<std::vector<double>> mean;
};

// The ensemble means of grouped sums, of all seeds or of all groups but one.
class GroupedProfileSeries {
 public:
  // Throws std::runtime_error when the rows' counts or sums differ in size (stored sums
  // that contradict each other, not a bad query).
  explicit GroupedProfileSeries(std::vector<GroupedProfileSums> rows);
  std::size_t bins() const { return bins_; }
  // The groups that hold a seed in any row.
  std::set<std::size_t> groups() const;
  // The most seeds behind one row.
  std::int64_t seeds() const;
  // The mean over every group but `left_out` (all groups when unset); rows without a
  // seed left are dropped.
  ProfileSeries series(std::optional<std::size_t> left_out = std::nullopt) const;

 private:
  std::vector<GroupedProfileSums> rows_;
  std::size_t groups_ = 0;
  std::size_t bins_ = 0;
  std::vector<double> total_count_;  // per row
  std::vector<double> total_sum_;    // per row, bins each
};

// The series' profile averaged over the samples within t (1 +- smoothing / 2); the sample
// nearest t when none lies there; empty for an empty series.
std::vector<double> window_mean(const ProfileSeries& series, double t, double smoothing);

// The linear profile u y / L_y at the centres of `bins` equal bins.
std::vector<double> linear_profile(double u, std::size_t bins);
// The bin centres y / L_y of `bins` equal bins.
std::vector<double> bin_centres(std::size_t bins);

}  // namespace shearflow::analysis
