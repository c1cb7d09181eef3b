#pragma once

#include <cstdint>
#include <vector>

#include "analysis/structural_relaxation.hpp"
#include "analysis/vogel_fulcher_fit.hpp"
#include "sample.hpp"

// tau(T) of glass-protocol runs (one per seed) and its Vogel-Fulcher fit: the table
// behind GET /api/v1/tables/tg (docs/API.md).
namespace shearflow::analysis {

// A temperature counts as equilibrated when its equilibration_time is at least this many
// times the slower of the collective tau and the cage-relative self tau_self (the disks
// must have left their cages); only those enter the Vogel-Fulcher fit.
inline constexpr double kEquilibrationMultiple = 3.0;
// The T_g convention: the T where the Vogel-Fulcher fit's tau reaches this multiple of
// the liquid's tau (the hottest equilibrated row's). (T_0 itself is not one here: the
// fits of docs/REPRODUCTION.md put it below 0.)
inline constexpr double kGlassTauMultiple = 100.0;
// Blocks of time origins per seed for the jackknife of tau.
inline constexpr std::size_t kOriginBlocksPerSeed = 2;

// One seed's glass samples, in time order.
struct GlassRun {
  std::int64_t seed = 0;
  std::vector<double> time;  // Sample::time, the end of each interval
  std::vector<GlassSample> glass;
};

struct GlassTemperatureRow {
  double T = 0.0;
  std::size_t seeds = 0;    // seeds with measured samples at T
  std::size_t samples = 0;  // measured samples, all seeds
  double k_0 = 0.0;         // the peak of the mean S(k) over them
  double S_k0 = 0.0;        // its height
  double k_shell = 0.0;     // the mean k_0 of the density modes the seeds sampled
  // Collective C(k, t) of the density modes: tau at 1/e with its jackknife error over
  // kOriginBlocksPerSeed blocks of time origins of each seed (NaN when C stays above 1/e).
  double tau = 0.0;
  double tau_error = 0.0;
  // The self part, cage-relative and plain, jackknifed over (seed, origin).
  double tau_self = 0.0;
  double tau_self_error = 0.0;
  double tau_self_plain = 0.0;
  bool equilibrated = false;        // equilibration_time >= kEquilibrationMultiple tau
  std::vector<double> correlation;  // pooled C(k_0, lag * sample_interval)
};

// Rows by decreasing T from the measured samples of each temperature.
std::vector<GlassTemperatureRow> glass_relaxation_table(const std::vector<GlassRun>& runs,
                                                        double sample_interval,
                                                        double equilibration_time);

// The Vogel-Fulcher fit over the equilibrated rows with finite tau and a positive error;
// when fewer than 4 qualify, every parameter is NaN and points says how many did.
VogelFulcherFit fit_glass_table(const std::vector<GlassTemperatureRow>& rows);

// The T where the fit reaches kGlassTauMultiple times the hottest fitted row's tau (NaN
// without a fit).
FitTemperature glass_tau_multiple_temperature(const std::vector<GlassTemperatureRow>& rows,
                                              const VogelFulcherFit& fit);

}  // namespace shearflow::analysis
