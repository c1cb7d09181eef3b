#include "analysis/seed_groups.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

double mean_from_sums(double sum, double count) {
  return count > 0.0 ? sum / count : kNaN;
}

double standard_error_from_sums(double sum, double squares, double count) {
  if (count < 2.0) return kNaN;
  const double variance = std::max(0.0, (squares - sum * sum / count) / (count - 1.0));
  return std::sqrt(variance / count);
}

GroupedProfileSeries::GroupedProfileSeries(std::vector<GroupedProfileSums> rows)
    : rows_(std::move(rows)) {
  if (rows_.empty()) return;
  groups_ = rows_.front().counts.size();
  bins_ = groups_ == 0 ? 0 : rows_.front().sums.size() / groups_;
  total_count_.assign(rows_.size(), 0.0);
  total_sum_.assign(rows_.size() * bins_, 0.0);
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const GroupedProfileSums& row = rows_[r];
    if (row.counts.size() != groups_ || row.sums.size() != groups_ * bins_) {
      throw std::runtime_error("grouped profile sums: row " + std::to_string(row.index) + " has " +
                               std::to_string(row.counts.size()) + " groups and " +
                               std::to_string(row.sums.size()) + " sums, expected " +
                               std::to_string(groups_) + " and " + std::to_string(groups_ * bins_));
    }
    for (std::size_t g = 0; g < groups_; ++g) {
      if (row.counts[g] == 0.0) continue;
      total_count_[r] += row.counts[g];
      for (std::size_t b = 0; b < bins_; ++b) {
        total_sum_[r * bins_ + b] += row.sums[g * bins_ + b];
      }
    }
  }
}

std::set<std::size_t> GroupedProfileSeries::groups() const {
  std::set<std::size_t> present;
  for (const auto& row : rows_) {
    for (std::size_t g = 0; g < groups_; ++g) {
      if (row.counts[g] > 0.0) present.insert(g);
    }
  }
  return present;
}

std::int64_t GroupedProfileSeries::seeds() const {
  double most = 0.0;
  for (double count : total_count_) most = std::max(most, count);
  return static_cast<std::int64_t>(most);
}

ProfileSeries GroupedProfileSeries::series(std::optional<std::size_t> left_out) const {
  ProfileSeries series;
  series.time.reserve(rows_.size());
  series.mean.reserve(rows_.size());
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const double left = left_out ? rows_[r].counts.at(*left_out) : 0.0;
    const double count = total_count_[r] - left;
    if (!(count > 0.0)) continue;
    std::vector<double> mean(total_sum_.begin() + r * bins_, total_sum_.begin() + (r + 1) * bins_);
    if (left > 0.0) {
      for (std::size_t b = 0; b < bins_; ++b) mean[b] -= rows_[r].sums[*left_out * bins_ + b];
    }
    for (double& v : mean) v /= count;
    series.time.push_back(rows_[r].time);
    series.mean.push_back(std::move(mean));
  }
  return series;
}

std::vector<double> window_mean(const ProfileSeries& series, double t, double smoothing) {
  std::vector<double> mean;
  std::size_t count = 0;
  const double half = 0.5 * smoothing * std::abs(t);
  for (std::size_t k = 0; k < series.time.size(); ++k) {
    if (series.time[k] < t - half || series.time[k] > t + half) continue;
    if (mean.empty()) mean.assign(series.mean[k].size(), 0.0);
    for (std::size_t b = 0; b < mean.size(); ++b) mean[b] += series.mean[k][b];
    ++count;
  }
  if (count == 0 && !series.time.empty()) {
    const auto nearest =
        std::min_element(series.time.begin(), series.time.end(),
                         [t](double a, double b) { return std::abs(a - t) < std::abs(b - t); });
    return series.mean[static_cast<std::size_t>(nearest - series.time.begin())];
  }
  for (double& v : mean) v /= static_cast<double>(count);
  return mean;
}

std::vector<double> bin_centres(std::size_t bins) {
  std::vector<double> centres;
  centres.reserve(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    centres.push_back((static_cast<double>(b) + 0.5) / static_cast<double>(bins));
  }
  return centres;
}

std::vector<double> linear_profile(double u, std::size_t bins) {
  std::vector<double> linear;
  linear.reserve(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    linear.push_back(u * (static_cast<double>(b) + 0.5) / static_cast<double>(bins));
  }
  return linear;
}

}  // namespace shearflow::analysis
