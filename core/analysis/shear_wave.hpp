#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "analysis/statistics.hpp"

// Shear-wave speed u_s of a prepared packing and t_s = 2 L_y / u_s (Results, Sec. III A):
// from the dispersion of the transverse current correlation (the paper's footnote
// [remark4], after Hansen & McDonald) and, as a rough cross-check, sqrt(G / rho).
namespace shearflow::analysis {

// C(t) = exp(-gamma t) [A cos(omega t) + B sin(omega t)] fitted to C_T(k, t) over its
// first lags: the propagating shear mode of Hansen & McDonald (Ch. 8), its line in
// C_T(k, nu) centred near omega with half width gamma (the sine term takes up the line's
// asymmetry). In an undamped harmonic packing C_T(k, t) is a sum of undamped normal-mode
// lines whose weights change from packing to packing; over its first periods it follows
// their weighted mean frequency, which the fit returns, instead of the strongest line.
struct DampedOscillation {
  double omega = 0.0;
  // From the fit's covariance when replicate_omega is empty (lags taken as independent:
  // a lower bound), else the delete-one-series jackknife of replicate_omega.
  double omega_error = 0.0;
  // Filled by transverse_current_spectra_from_currents from two or more series: omega
  // refitted with series s left out, for each s (NaN where that refit fails).
  std::vector<double> replicate_omega;
  double gamma = 0.0;
  double cosine_amplitude = 0.0;  // A
  double sine_amplitude = 0.0;    // B
  double fit_time = 0.0;          // lags 0..fit_time were fitted
};

// fit_periods: the fit covers lags up to fit_periods * 2 pi / omega (all lags if fewer).
struct DampedOscillationOptions {
  double fit_periods = 2.0;
};

// Least-squares fit (Levenberg-Marquardt from the best point of an (omega, gamma) grid,
// started at the first zero of C(t)); the window follows the fitted omega. nullopt when
// C(0) <= 0, C(t) does not change sign within the lags, a period spans fewer than 4
// lags, fewer than 8 lags fall in the window, or the mode is overdamped (gamma >=
// omega). Throws std::invalid_argument when lag_time and correlation differ in length
// or fit_periods is not positive.
std::optional<DampedOscillation> fit_damped_oscillation(
    const std::vector<double>& lag_time, const std::vector<double>& correlation,
    const DampedOscillationOptions& options = {});

// Choices for C_T(k, nu):
// - modes: the n of k = 2 pi n / L_x (k along x, the periodic direction) to measure;
//   default 1, 2, 3, the three longest waves, where nu(k) is still linear.
// - max_lag: lags 0..max_lag frames of C_T(k, t); 0 means half the frames, so every lag
//   is averaged over at least half of the time origins.
// - The time transform is windowed (Hann taper over the lags) to suppress the ringing
//   of the finite lag range, and evaluated on a grid oversampling times finer than
//   pi / (max_lag dt), from 0 to the Nyquist frequency pi / dt.
// - nu is an angular frequency (rad per unit time), so a linear dispersion reads
//   nu = u_s k.
struct TransverseCurrentOptions {
  std::vector<int> modes = {1, 2, 3};
  std::size_t max_lag = 0;
  std::size_t oversampling = 8;
  bool hann_window = true;
  DampedOscillationOptions oscillation;
};

// C_T(k, t) and C_T(k, nu) of one wave number.
struct TransverseCurrentMode {
  int n = 0;
  double k = 0.0;
  std::vector<double> lag_time;     // m * frame_interval, m = 0..max_lag
  std::vector<double> correlation;  // C_T(k, t) = (k^2 / N) <j_perp(k, t) j_perp(-k, 0)>
  std::vector<double> frequency;    // nu grid
  std::vector<double> spectrum;     // C_T(k, nu) = int dt C_T(k, t) cos(nu t)
  // The highest interior local maximum of the spectrum (parabolic refinement); nullopt
  // when the spectrum has none. Jumps between normal-mode lines of an undamped packing,
  // so u_s comes from the fit below instead.
  std::optional<double> peak_frequency;
  // fit_damped_oscillation of C_T(k, t) (with the jackknife over series when there are
  // several); nullopt when it fails (overdamped or too slow for the lags at this k).
  std::optional<DampedOscillation> oscillation;
};

// C_T for each mode from frames of particle positions x (along the periodic direction)
// and velocities v_y (transverse), every frame with the same N particles in the same
// order, frames frame_interval apart; averaged over all time origins. The real part is
// kept (the imaginary part averages to zero by time-reversal symmetry).
// Throws std::invalid_argument on empty, ragged or mismatched frames, a non-positive
// interval or box length, a mode n < 1, or max_lag >= the number of frames.
std::vector<TransverseCurrentMode> transverse_current_spectra(
    const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& v_y,
    double frame_interval, double L_x, const TransverseCurrentOptions& options = {});

// The same from sampled transverse currents instead of frames (the shear_wave protocol's
// Sample::transverse_current): seeds[s][f] = (Re j_1, Im j_1, Re j_2, Im j_2, ...) of
// j_perp(k_n, t) = sum_l v_l,y exp(-i k_n x_l), k_n = 2 pi n / L_x, for series s at
// frame f, frames frame_interval apart. C_T(k, t) = (k^2 / particles) <j(t0 + t) j*(t0)>
// averaged over every time origin of every series (independent packings of one point);
// max_lag = 0 means half the shortest series. Throws std::invalid_argument on no series,
// ragged frames, a mode not sampled, particles = 0, or too few frames.
std::vector<TransverseCurrentMode> transverse_current_spectra_from_currents(
    const std::vector<std::vector<std::vector<double>>>& seeds, std::size_t particles,
    double frame_interval, double L_x, const TransverseCurrentOptions& options = {});

// Which k count as the linear part of the dispersion: from the smallest k with a fitted
// oscillation upward, while nu(k) / k stays within linear_tolerance (relative) of the
// smallest k's value, or within linear_sigmas standard errors of the difference; the
// first k outside ends the linear part.
struct DispersionOptions {
  double linear_tolerance = 0.10;
  double linear_sigmas = 2.0;
};

// u_s from the linear part of the dispersion: nu = u_s k through the origin, weighted
// by 1 / sigma_nu^2 (equal weights unless every sigma_nu is positive and finite). Its
// standard error: the delete-one-series jackknife of that same fit when every k used
// has all its replicate_omega (errors of the k of one packing are correlated); else
// 1 / sqrt(sum k^2 / sigma^2) scaled up by sqrt(chi^2 / (n - 1)) when that exceeds 1
// (equal weights: the residual scatter; one k: its sigma_nu / k).
struct ShearWaveSpeed {
  double u_s = 0.0;
  double standard_error = 0.0;
  double reduced_chi_squared = 0.0;  // chi^2 / (n - 1) of the weighted fit; NaN for one k
  std::size_t replicates = 0;        // series in the jackknife error; 0 when not used
  std::vector<int> n;                // the modes used (the linear part), ascending k
  std::vector<double> k;
  std::vector<double> nu;  // their fitted frequencies omega
  std::vector<double> nu_error;
};
// Throws std::invalid_argument when no mode has a fitted oscillation, or on a
// non-positive linear_tolerance or negative linear_sigmas.
ShearWaveSpeed shear_wave_speed(const std::vector<TransverseCurrentMode>& modes,
                                const DispersionOptions& options = {});

// transverse_current_spectra followed by shear_wave_speed.
ShearWaveSpeed shear_wave_speed_from_current(const std::vector<std::vector<double>>& x,
                                             const std::vector<std::vector<double>>& v_y,
                                             double frame_interval, double L_x,
                                             const TransverseCurrentOptions& options = {},
                                             const DispersionOptions& dispersion = {});

// Mass per area of the packing (2D density rho): total mass / (L_x L_y).
double areal_mass_density(double total_mass, double area);

// u_s = sqrt(G / rho) from the static shear modulus G and the mass per area rho.
// Throws std::invalid_argument unless G >= 0 and rho > 0.
double shear_wave_speed_from_modulus(double shear_modulus, double density);

// t_s = 2 L_y / u_s: time for a shear wave to cross the cell and back (Sec. III A).
double shear_wave_transit_time(double L_y, double shear_wave_speed);

}  // namespace shearflow::analysis
