#include "analysis/glass_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "glass_protocol.hpp"

namespace shearflow::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

std::vector<GlassTemperatureRow> glass_relaxation_table(const std::vector<GlassRun>& runs,
                                                        double sample_interval,
                                                        double equilibration_time) {
  if (!(sample_interval > 0.0)) {
    throw std::invalid_argument(
        "glass table: sample_interval = " + std::to_string(sample_interval) + " must be positive");
  }
  std::map<double, GlassTemperatureRow, std::greater<>> rows;
  std::map<double, std::vector<CorrelationBlock>, std::greater<>> collective, self, plain;
  std::map<double, std::vector<std::vector<double>>, std::greater<>> structure;
  std::map<double, std::vector<double>, std::greater<>> shells;
  for (const GlassRun& run : runs) {
    if (run.time.size() != run.glass.size()) {
      throw std::invalid_argument("glass table: seed " + std::to_string(run.seed) + " has " +
                                  std::to_string(run.time.size()) + " times and " +
                                  std::to_string(run.glass.size()) + " samples");
    }
    // The measured samples of each temperature, in order.
    std::map<double, std::vector<std::size_t>, std::greater<>> by_temperature;
    for (std::size_t s = 0; s < run.glass.size(); ++s) {
      if (run.glass[s].measured) by_temperature[run.glass[s].temperature].push_back(s);
    }
    for (const auto& [T, indices] : by_temperature) {
      GlassTemperatureRow& row = rows[T];
      row.T = T;
      row.seeds += 1;
      row.samples += indices.size();
      shells[T].push_back(run.glass[indices.front()].k_0);
      std::vector<std::vector<double>> modes;
      for (std::size_t s : indices) {
        modes.push_back(run.glass[s].density_modes);
        structure[T].push_back(run.glass[s].structure_factor);
      }
      const std::size_t blocks = std::min(kOriginBlocksPerSeed, modes.size());
      for (auto& block : collective_correlation_blocks(modes, blocks, modes.size() - 1)) {
        collective[T].push_back(std::move(block));
      }
      // One self block per time origin: the origin at time - lag of each value.
      std::map<long long, std::pair<std::vector<std::size_t>, std::vector<double>>> origins,
          plain_origins;
      for (std::size_t s : indices) {
        const GlassSample& g = run.glass[s];
        for (std::size_t o = 0; o < g.self_lags.size(); ++o) {
          const long long origin = std::llround((run.time[s] - g.self_lags[o]) / sample_interval);
          const auto lag = static_cast<std::size_t>(std::llround(g.self_lags[o] / sample_interval));
          origins[origin].first.push_back(lag);
          origins[origin].second.push_back(g.self_intermediate[o]);
          plain_origins[origin].first.push_back(lag);
          plain_origins[origin].second.push_back(g.self_intermediate_plain[o]);
        }
      }
      for (const auto& [origin, values] : origins) {
        auto block = self_correlation_block(values.first, values.second);
        // C_s(0) = 1 by definition: J_0(0) = 1.
        if (!block.numerator.empty()) {
          block.numerator[0] = 1.0;
          block.denominator[0] = 1.0;
        }
        self[T].push_back(std::move(block));
      }
      for (const auto& [origin, values] : plain_origins) {
        auto block = self_correlation_block(values.first, values.second);
        if (!block.numerator.empty()) {
          block.numerator[0] = 1.0;
          block.denominator[0] = 1.0;
        }
        plain[T].push_back(std::move(block));
      }
    }
  }
  std::vector<GlassTemperatureRow> table;
  for (auto& [T, row] : rows) {
    const StructurePeak peak = structure_factor_peak(
        mean_structure_factor(structure[T]), kStructureBinWidth, kPeakWindowLow, kPeakWindowHigh);
    row.k_0 = peak.k_0;
    row.S_k0 = peak.height;
    double shell = 0.0;
    for (double k : shells[T]) shell += k / static_cast<double>(shells[T].size());
    row.k_shell = shell;
    const RelaxationTime tau = relaxation_time(collective[T], sample_interval);
    row.tau = tau.tau;
    row.tau_error = tau.tau_error;
    row.correlation = tau.correlation;
    const RelaxationTime tau_self = relaxation_time(self[T], sample_interval);
    row.tau_self = tau_self.tau;
    row.tau_self_error = tau_self.tau_error;
    row.tau_self_plain = relaxation_time(plain[T], sample_interval).tau;
    row.equilibrated =
        std::isfinite(row.tau) && std::isfinite(row.tau_self) &&
        equilibration_time >= kEquilibrationMultiple * std::max(row.tau, row.tau_self);
    table.push_back(std::move(row));
  }
  return table;
}

namespace {

bool fitted(const GlassTemperatureRow& row) {
  return row.equilibrated && std::isfinite(row.tau_error) && row.tau_error > 0.0;
}

}  // namespace

FitTemperature glass_tau_multiple_temperature(const std::vector<GlassTemperatureRow>& rows,
                                              const VogelFulcherFit& fit) {
  if (!std::isfinite(fit.T_0)) return {kNaN, kNaN};
  for (const auto& row : rows) {  // by decreasing T: the first fitted row is the hottest
    if (fitted(row)) return vogel_fulcher_temperature(fit, kGlassTauMultiple * row.tau);
  }
  return {kNaN, kNaN};
}

VogelFulcherFit fit_glass_table(const std::vector<GlassTemperatureRow>& rows) {
  std::vector<double> T, tau, error;
  for (const auto& row : rows) {
    if (!fitted(row)) continue;
    T.push_back(row.T);
    tau.push_back(row.tau);
    error.push_back(row.tau_error);
  }
  if (T.size() < 4) {
    VogelFulcherFit none;
    none.tau_0 = none.A = none.T_0 = kNaN;
    none.tau_0_error = none.A_error = none.T_0_error = kNaN;
    none.points = T.size();
    return none;
  }
  return fit_vogel_fulcher(T, tau, error);
}

}  // namespace shearflow::analysis
