#pragma once

#include <cstddef>
#include <vector>

// The structural relaxation of the glass protocol (core/glass_protocol.hpp): the first
// peak k_0 of S(k), the normalised correlation C(k_0, t) of the density modes (collective)
// or its self part, and tau where C falls to 1/e, with a jackknife error over blocks of
// time origins of each seed.
namespace shearflow::analysis {

// The first peak of a binned S(k) (bin b covers [b, b + 1) * bin_width; empty bins hold
// 0): the largest bin with its centre in [k_low, k_high], refined by the parabola through
// it and its two neighbours. Throws std::invalid_argument when no bin lies in the window.
struct StructurePeak {
  double k_0 = 0.0;
  double height = 0.0;  // S(k_0) of the parabola
};
StructurePeak structure_factor_peak(const std::vector<double>& structure_factor, double bin_width,
                                    double k_low, double k_high);

// Element-wise mean of equally long S(k) series (samples of one or more seeds).
std::vector<double> mean_structure_factor(const std::vector<std::vector<double>>& series);

// Sums behind a correlation function on lags 0, 1, ... (in samples) from one block of
// time origins: C(lag) = numerator[lag] / denominator[lag] when pooled over blocks.
struct CorrelationBlock {
  std::vector<double> numerator;
  std::vector<double> denominator;
};

// Collective density correlation of a series of density modes (each entry one sample:
// (Re, Im) pairs of rho_k for the same wave vectors, equally spaced in time), from the
// time origins [origin_begin, origin_end) and lags up to max_lag with origin + lag inside
// the series: numerator sum_k Re[rho_k(t0 + lag) conj rho_k(t0)], denominator
// sum_k (|rho_k(t0)|^2 + |rho_k(t0 + lag)|^2) / 2, so that C(0) = 1.
// Throws std::invalid_argument for an empty or ragged series or an origin range outside it.
CorrelationBlock collective_correlation_block(const std::vector<std::vector<double>>& modes,
                                              std::size_t origin_begin, std::size_t origin_end,
                                              std::size_t max_lag);

// The blocks of a series: its origins cut into `blocks` contiguous parts of equal length
// (the last takes the remainder), each with lags up to max_lag.
std::vector<CorrelationBlock> collective_correlation_blocks(
    const std::vector<std::vector<double>>& modes, std::size_t blocks, std::size_t max_lag);

// A self part sampled directly at lags (lag index, value) from one time origin: a block
// with numerator value and denominator 1 at each lag it has.
CorrelationBlock self_correlation_block(const std::vector<std::size_t>& lag_index,
                                        const std::vector<double>& values);

// The pooled correlation of blocks: C(lag) = sum numerator / sum denominator, NaN where
// no block reaches the lag.
std::vector<double> pooled_correlation(const std::vector<CorrelationBlock>& blocks);

// First time C falls to `level`, linear between the samples bracketing it (times
// lag * lag_time); NaN when C stays above it.
double crossing_time(const std::vector<double>& correlation, double lag_time, double level);

// tau where the pooled C falls to 1/e, with the delete-one-block jackknife error over
// the blocks (NaN with fewer than 2 blocks or when a replicate never falls to 1/e).
struct RelaxationTime {
  double tau = 0.0;  // NaN when the pooled C stays above 1/e
  double tau_error = 0.0;
  std::size_t blocks = 0;
  std::vector<double> correlation;  // the pooled C(lag)
};
RelaxationTime relaxation_time(const std::vector<CorrelationBlock>& blocks, double lag_time);

}  // namespace shearflow::analysis
