#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "analysis/ensemble.hpp"
#include "analysis/statistics.hpp"

// The paper's degree of nonlinearity of the velocity profile and the time t_l at which
// the profile has become linear (Results, Figs. 3 and 7).
namespace shearflow::analysis {

// Choices for Delta(t):
// - excluded_bins: bins left out next to EACH wall before averaging over y. Default 1:
//   the paper excludes "layers immediately adjacent to the top and bottom walls"; with
//   bins of about 2 large diameters one bin is that layer (it holds the particles that
//   touch the rough wall, and its reference velocity next to the fixed wall is ~0, so
//   the ratio there is noise).
// - reference_window: the window [t_start, t_end] of the time and ensemble average
//   <v_x(y)>_t, "after the evolution of the profile has ended". Default (unset): the last
//   reference_fraction = 25% of the available sample times; the caller should set it
//   when it knows the run is long compared with t_l (the paper's runs go to >= 10 t_l).
// - Bins whose reference |<v_x(y)>_t| is below 1e-12 of the largest one are skipped
//   (the ratio is undefined there).
// - smoothing: relative width w of a running mean in log time (t (1 +- w/2)) applied to
//   the ensemble profiles before t_l is read (smoothed_delta). The profile is averaged
//   first and the absolute value taken after, so the noise floor of <Delta>_y falls as
//   the window holds more independent samples; a running mean of Delta itself would keep
//   the floor at the mean |noise|. Default 0 (no smoothing).
// - reference_profile: a fixed reference instead of the late-window average, e.g. the
//   linear profile u y / L_y, against which a vibrated system's steady nonlinear profile
//   keeps a nonzero <Delta>_y (the paper's Fig. 7). The window still gives the drift.
struct NonlinearityOptions {
  std::size_t excluded_bins = 1;
  std::optional<TimeWindow> reference_window;
  std::optional<std::vector<double>> reference_profile;
  double reference_fraction = 0.25;
  double smoothing = 0.0;
};

// <Delta(t)>_y against t, with what it was measured against.
struct NonlinearityCurve {
  std::vector<double> time;
  std::vector<double> delta;           // <Delta(t)>_y of each sample's ensemble profile
  std::vector<double> smoothed_delta;  // <Delta>_y of the profiles smoothed in log time
  // The signed mean of 1 - v_x / <v_x>_t over the same bins (mean_signed_nonlinearity):
  // > 0 below the reference, < 0 above; a profile jumping above and below it alternates
  // in sign while delta stays large. Raw and of the smoothed profiles.
  std::vector<double> signed_delta;
  std::vector<double> smoothed_signed_delta;
  std::vector<std::size_t> seeds;  // seeds behind <v_x(y,t)> at each time
  TimeWindow reference_window;
  std::vector<double> reference_v_x;  // <v_x(y)>_t per bin
  std::size_t first_bin = 0;          // central bins averaged: [first_bin, last_bin)
  std::size_t last_bin = 0;
  // <Delta>_y of the reference window's second half against its first half: a check that
  // the window is steady. Comparable to the threshold means the profile still evolves
  // inside the window and t_l will come out too early. NaN with fewer than 2 samples.
  double reference_drift = 0.0;
};

// <Delta>_y = mean over the central bins of |1 - v_x(y) / reference(y)| for one profile.
// Throws std::invalid_argument when the lengths differ or no central bin is left.
double mean_nonlinearity(const std::vector<double>& v_x, const std::vector<double>& reference,
                         std::size_t excluded_bins);

// The signed counterpart: mean over the same bins of 1 - v_x(y) / reference(y). Its
// magnitude is at most mean_nonlinearity's; they are equal when the profile lies on one
// side of the reference in every bin. Throws as mean_nonlinearity.
double mean_signed_nonlinearity(const std::vector<double>& v_x,
                                const std::vector<double>& reference, std::size_t excluded_bins);

// The noise floor of <Delta>_y: its expected value for a linear profile measured with
// per-bin standard errors `error` against `reference`, mean over the central bins of
// sqrt(2 / pi) error / |reference| (the mean of a folded normal). A t_l whose floor is
// comparable to the threshold was set by the noise, not by the profile: an upper bound.
// Bins skipped as in mean_nonlinearity; NaN errors give NaN.
double nonlinearity_noise_floor(const std::vector<double>& reference,
                                const std::vector<double>& error, std::size_t excluded_bins);

// <Delta(t)>_y from ensemble-mean v_x profiles at ascending times (one per time).
// Throws std::invalid_argument on empty or inconsistent input or an empty window.
NonlinearityCurve degree_of_nonlinearity(const std::vector<double>& time,
                                         const std::vector<std::vector<double>>& mean_v_x,
                                         const NonlinearityOptions& options = {});

// The same from an ensemble series (ensemble_average).
NonlinearityCurve degree_of_nonlinearity(const std::vector<EnsembleSample>& ensemble,
                                         const NonlinearityOptions& options = {});

// t_l: the time after which <Delta(t)>_y stays below threshold up to the last sample.
// The crossing is interpolated linearly between the last sample at or above threshold
// and the next one; when every sample is below, t_l is the first sample time (an upper
// bound); std::nullopt ("not reached") when the last sample is not below threshold.
// "Stays below" can only be judged over the samples so far: a live run may still cross.
std::optional<double> linearization_time(const std::vector<double>& time,
                                         const std::vector<double>& delta, double threshold = 0.05);
// From a curve, read from its smoothed_delta (see NonlinearityOptions::smoothing; with
// few seeds the raw curve's noise floor sits above the threshold at small u, and one
// noisy late sample would push t_l to the end of the run). Whether the reference window
// lay after the evolution had ended is judged apart: linearization_checks.
std::optional<double> linearization_time(const NonlinearityCurve& curve, double threshold = 0.05);

// The reference <v_x(y)>_t must be the profile "after the evolution has ended". A t_l
// measured against a window that starts soon after it is measured against a profile
// that is still changing (Delta is small there because the profile is compared with
// itself). Rule: the window starts at least reference_separation t_l after t = 0,
// t_l <= t_start / reference_separation; with 2, at least one t_l of the settled profile
// lies between t_l and the window (the paper's runs go to >= 10 t_l).
constexpr double kReferenceSeparation = 2.0;

// Why a t_l is not the decay time of the profile, and so stays out of the Eq. (6) fit.
enum class Unresolved {
  NoiseFloor,       // noise_floor >= threshold / 2: t_l set by the noise (an upper bound)
  ReferenceDrift,   // reference_drift >= threshold / 2: the reference itself still moves
  ReferenceWindow,  // t_l > t_start / kReferenceSeparation (see above)
  SeedSpread,       // t_l_error >= t_l: the seed groups disagree on t_l by more than t_l itself
};
// "noise_floor", "reference_drift", "reference_window", "seed_spread".
const char* unresolved_name(Unresolved reason);

// The checks behind one t_l. NaN noise_floor, reference_drift or t_l_error (not
// measurable, e.g. one seed group or one sample in the window) passes that check; a t_l
// not reached passes the window check (there is nothing to resolve), and so does one
// measured against a fixed reference profile (reference_window nullopt). A t_l whose
// jackknife error is as large as itself is not determined by its seeds (replicates that
// leave out one group swing from near 0 to many times t_l): on the log scale of Eq. (6)
// it has no place, and in the fit's own jackknife it would move u_l and beta at will.
std::vector<Unresolved> linearization_checks(
    std::optional<double> t_l, double noise_floor, double reference_drift,
    const std::optional<TimeWindow>& reference_window, double threshold,
    double t_l_error = std::numeric_limits<double>::quiet_NaN());

// For a t_l that fails the window check: the time of the last sample a run must reach
// for late_window(times, reference_fraction) to start at or after kReferenceSeparation
// t_l, when its samples are spaced `spacing` apart from `t_first`. Exact for that grid
// (late_window keeps the last ceil(fraction n) of n samples); nullopt for fraction 1,
// whose window always starts at t_first. A longer run also moves the reference and so
// t_l itself: recheck after the rerun. Throws std::invalid_argument for spacing <= 0.
std::optional<double> last_sample_for_reference(double t_l, double t_first, double spacing,
                                                double reference_fraction);

// Running mean in log time: each value replaced by the mean of the values whose time lies
// within t (1 +- relative_width / 2), a window of constant width on a log-t axis (the
// paper's Fig. 3). relative_width = 0 returns the values unchanged.
std::vector<double> smooth_in_log_time(const std::vector<double>& time,
                                       const std::vector<double>& values, double relative_width);
// The same for profiles, bin by bin (every profile of one length).
std::vector<std::vector<double>> smooth_in_log_time(
    const std::vector<double>& time, const std::vector<std::vector<double>>& profiles,
    double relative_width);

}  // namespace shearflow::analysis
