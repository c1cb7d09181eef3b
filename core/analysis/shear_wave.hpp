#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "analysis/statistics.hpp"

// Shear-wave speed u_s of a prepared packing and t_s = 2 L_y / u_s (Results, Sec. III A):
// from the dispersion of the transverse current correlation (the paper's footnote
// [remark4], after Hansen & McDonald) and, as a rough cross-check, sqrt(G / rho).
namespace shearflow::analysis {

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
};

// C_T(k, t) and C_T(k, nu) of one wave number.
struct TransverseCurrentMode {
  int n = 0;
  double k = 0.0;
  std::vector<double> lag_time;     // m * frame_interval, m = 0..max_lag
  std::vector<double> correlation;  // C_T(k, t) = (k^2 / N) <j_perp(k, t) j_perp(-k, 0)>
  std::vector<double> frequency;    // nu grid
  std::vector<double> spectrum;     // C_T(k, nu) = int dt C_T(k, t) cos(nu t)
  // The highest interior local maximum of the spectrum (parabolic refinement), i.e. the
  // propagating shear mode; nullopt when the spectrum has none (overdamped at this k).
  std::optional<double> peak_frequency;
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

// u_s from a dispersion relation: slope of nu(k) through the origin, with its standard
// error (NaN from one mode).
struct ShearWaveSpeed {
  double u_s = 0.0;
  double standard_error = 0.0;
  std::vector<double> k;   // the modes used (those with a peak)
  std::vector<double> nu;  // their peak frequencies
};
// Throws std::invalid_argument when no mode has a peak.
ShearWaveSpeed shear_wave_speed(const std::vector<TransverseCurrentMode>& modes);

// transverse_current_spectra followed by shear_wave_speed.
ShearWaveSpeed shear_wave_speed_from_current(const std::vector<std::vector<double>>& x,
                                             const std::vector<std::vector<double>>& v_y,
                                             double frame_interval, double L_x,
                                             const TransverseCurrentOptions& options = {});

// Mass per area of the packing (2D density rho): total mass / (L_x L_y).
double areal_mass_density(double total_mass, double area);

// u_s = sqrt(G / rho) from the static shear modulus G and the mass per area rho.
// Throws std::invalid_argument unless G >= 0 and rho > 0.
double shear_wave_speed_from_modulus(double shear_modulus, double density);

// t_s = 2 L_y / u_s: time for a shear wave to cross the cell and back (Sec. III A).
double shear_wave_transit_time(double L_y, double shear_wave_speed);

}  // namespace shearflow::analysis
