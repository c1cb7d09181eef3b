#include "analysis/structural_relaxation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "analysis/statistics.hpp"

namespace shearflow::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

StructurePeak structure_factor_peak(const std::vector<double>& structure_factor, double bin_width,
                                    double k_low, double k_high) {
  std::size_t best = structure_factor.size();
  for (std::size_t b = 0; b < structure_factor.size(); ++b) {
    const double centre = (static_cast<double>(b) + 0.5) * bin_width;
    if (centre < k_low || centre > k_high || structure_factor[b] <= 0.0) continue;
    if (best == structure_factor.size() || structure_factor[b] > structure_factor[best]) best = b;
  }
  if (best == structure_factor.size()) {
    throw std::invalid_argument("structure factor: no filled bin with its centre in [" +
                                std::to_string(k_low) + ", " + std::to_string(k_high) + "]");
  }
  StructurePeak peak{(static_cast<double>(best) + 0.5) * bin_width, structure_factor[best]};
  if (best == 0 || best + 1 >= structure_factor.size()) return peak;
  const double left = structure_factor[best - 1], middle = structure_factor[best],
               right = structure_factor[best + 1];
  if (left <= 0.0 || right <= 0.0) return peak;  // an empty neighbour: no parabola
  const double curvature = left - 2.0 * middle + right;
  if (curvature >= 0.0) return peak;
  const double shift = 0.5 * (left - right) / curvature;  // in bins, |shift| <= 1/2
  peak.k_0 += shift * bin_width;
  peak.height = middle - 0.25 * (left - right) * shift;
  return peak;
}

std::vector<double> mean_structure_factor(const std::vector<std::vector<double>>& series) {
  if (series.empty()) throw std::invalid_argument("structure factor: no samples to average");
  std::vector<double> mean(series.front().size(), 0.0);
  for (const auto& s : series) {
    if (s.size() != mean.size()) {
      throw std::invalid_argument("structure factor: samples have " + std::to_string(s.size()) +
                                  " and " + std::to_string(mean.size()) + " bins");
    }
    for (std::size_t b = 0; b < s.size(); ++b) mean[b] += s[b] / static_cast<double>(series.size());
  }
  return mean;
}

CorrelationBlock collective_correlation_block(const std::vector<std::vector<double>>& modes,
                                              std::size_t origin_begin, std::size_t origin_end,
                                              std::size_t max_lag) {
  if (modes.empty()) throw std::invalid_argument("correlation: empty series of density modes");
  const std::size_t width = modes.front().size();
  for (const auto& m : modes) {
    if (m.size() != width || width % 2 != 0) {
      throw std::invalid_argument("correlation: density modes of " + std::to_string(m.size()) +
                                  " and " + std::to_string(width) +
                                  " values in one series (want equal, even lengths)");
    }
  }
  if (origin_begin > origin_end || origin_end > modes.size()) {
    throw std::invalid_argument("correlation: origins [" + std::to_string(origin_begin) + ", " +
                                std::to_string(origin_end) + ") outside a series of " +
                                std::to_string(modes.size()));
  }
  CorrelationBlock block;
  block.numerator.assign(max_lag + 1, 0.0);
  block.denominator.assign(max_lag + 1, 0.0);
  for (std::size_t origin = origin_begin; origin < origin_end; ++origin) {
    const auto& a = modes[origin];
    for (std::size_t lag = 0; lag <= max_lag && origin + lag < modes.size(); ++lag) {
      const auto& b = modes[origin + lag];
      double cross = 0.0, power = 0.0;
      for (std::size_t i = 0; i < width; i += 2) {
        cross += b[i] * a[i] + b[i + 1] * a[i + 1];
        power += 0.5 * (a[i] * a[i] + a[i + 1] * a[i + 1] + b[i] * b[i] + b[i + 1] * b[i + 1]);
      }
      block.numerator[lag] += cross;
      block.denominator[lag] += power;
    }
  }
  return block;
}

std::vector<CorrelationBlock> collective_correlation_blocks(
    const std::vector<std::vector<double>>& modes, std::size_t blocks, std::size_t max_lag) {
  if (blocks == 0 || blocks > modes.size()) {
    throw std::invalid_argument("correlation: " + std::to_string(blocks) +
                                " blocks of origins for a series of " +
                                std::to_string(modes.size()));
  }
  std::vector<CorrelationBlock> result;
  const std::size_t length = modes.size() / blocks;
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t end = b + 1 == blocks ? modes.size() : (b + 1) * length;
    result.push_back(collective_correlation_block(modes, b * length, end, max_lag));
  }
  return result;
}

CorrelationBlock self_correlation_block(const std::vector<std::size_t>& lag_index,
                                        const std::vector<double>& values) {
  if (lag_index.size() != values.size()) {
    throw std::invalid_argument("correlation: " + std::to_string(lag_index.size()) + " lags and " +
                                std::to_string(values.size()) + " values");
  }
  CorrelationBlock block;
  const std::size_t lags =
      lag_index.empty() ? 0 : *std::max_element(lag_index.begin(), lag_index.end()) + 1;
  block.numerator.assign(lags, 0.0);
  block.denominator.assign(lags, 0.0);
  for (std::size_t i = 0; i < values.size(); ++i) {
    block.numerator[lag_index[i]] += values[i];
    block.denominator[lag_index[i]] += 1.0;
  }
  return block;
}

std::vector<double> pooled_correlation(const std::vector<CorrelationBlock>& blocks) {
  std::size_t lags = 0;
  for (const auto& block : blocks) lags = std::max(lags, block.numerator.size());
  std::vector<double> numerator(lags, 0.0), denominator(lags, 0.0);
  for (const auto& block : blocks) {
    for (std::size_t lag = 0; lag < block.numerator.size(); ++lag) {
      numerator[lag] += block.numerator[lag];
      denominator[lag] += block.denominator[lag];
    }
  }
  std::vector<double> correlation(lags);
  for (std::size_t lag = 0; lag < lags; ++lag) {
    correlation[lag] = denominator[lag] > 0.0 ? numerator[lag] / denominator[lag] : kNaN;
  }
  return correlation;
}

double crossing_time(const std::vector<double>& correlation, double lag_time, double level) {
  for (std::size_t lag = 1; lag < correlation.size(); ++lag) {
    const double before = correlation[lag - 1], after = correlation[lag];
    if (std::isnan(after)) return kNaN;
    if (after <= level) {
      const double fraction = before > after ? (before - level) / (before - after) : 1.0;
      return (static_cast<double>(lag - 1) + std::clamp(fraction, 0.0, 1.0)) * lag_time;
    }
  }
  return kNaN;
}

RelaxationTime relaxation_time(const std::vector<CorrelationBlock>& blocks, double lag_time) {
  const double level = std::exp(-1.0);
  RelaxationTime result;
  result.blocks = blocks.size();
  result.correlation = pooled_correlation(blocks);
  result.tau = crossing_time(result.correlation, lag_time, level);
  result.tau_error = kNaN;
  if (blocks.size() < 2 || std::isnan(result.tau)) return result;
  std::vector<double> replicates;
  for (std::size_t left_out = 0; left_out < blocks.size(); ++left_out) {
    std::vector<CorrelationBlock> rest;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      if (b != left_out) rest.push_back(blocks[b]);
    }
    const double tau = crossing_time(pooled_correlation(rest), lag_time, level);
    if (std::isnan(tau)) return result;
    replicates.push_back(tau);
  }
  result.tau_error = jackknife_error(replicates);
  return result;
}

}  // namespace shearflow::analysis
