#include "analysis/shear_wave.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

namespace {

// C_T(k, nu) of a mode whose C_T(k, t) is filled, and its propagating peak:
// C_T(k, nu) = dt [C(0) + 2 sum_m w_m C(m) cos(nu m dt)], C even in t.
void fill_spectrum(TransverseCurrentMode& mode, double frame_interval, std::size_t max_lag,
                   std::size_t oversampling, bool hann_window) {
  std::vector<double> tapered(max_lag + 1);
  for (std::size_t m = 0; m <= max_lag; ++m) {
    const double w = hann_window
                         ? 0.5 * (1.0 + std::cos(std::numbers::pi * static_cast<double>(m) /
                                                 static_cast<double>(max_lag + 1)))
                         : 1.0;
    tapered[m] = w * mode.correlation[m];
  }
  const std::size_t grid = oversampling * max_lag + 1;
  const double nyquist = std::numbers::pi / frame_interval;
  mode.frequency.resize(grid);
  mode.spectrum.resize(grid);
  for (std::size_t j = 0; j < grid; ++j) {
    const double nu = nyquist * static_cast<double>(j) / static_cast<double>(grid - 1);
    // Clenshaw's recurrence for sum_m a_m cos(m theta), a_0 = C(0), a_m = 2 w_m C(m).
    const double cos_theta = std::cos(nu * frame_interval);
    double b1 = 0.0, b2 = 0.0;
    for (std::size_t m = max_lag; m >= 1; --m) {
      const double b0 = 2.0 * tapered[m] + 2.0 * cos_theta * b1 - b2;
      b2 = b1;
      b1 = b0;
    }
    mode.frequency[j] = nu;
    mode.spectrum[j] = frame_interval * (tapered[0] + b1 * cos_theta - b2);
  }

  std::size_t best = 0;
  for (std::size_t j = 1; j + 1 < grid; ++j) {
    const bool local_max =
        mode.spectrum[j] > mode.spectrum[j - 1] && mode.spectrum[j] >= mode.spectrum[j + 1];
    if (local_max && (best == 0 || mode.spectrum[j] > mode.spectrum[best])) best = j;
  }
  if (best != 0) {
    const double s0 = mode.spectrum[best - 1], s1 = mode.spectrum[best],
                 s2 = mode.spectrum[best + 1];
    const double curvature = s0 - 2.0 * s1 + s2;
    const double shift = curvature < 0.0 ? 0.5 * (s0 - s2) / curvature : 0.0;
    const double step = mode.frequency[1] - mode.frequency[0];
    mode.peak_frequency = mode.frequency[best] + shift * step;
  }
}

}  // namespace

std::vector<TransverseCurrentMode> transverse_current_spectra(
    const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& v_y,
    double frame_interval, double L_x, const TransverseCurrentOptions& options) {
  const std::size_t frames = x.size();
  if (frames < 2) throw std::invalid_argument("transverse current: needs at least 2 frames");
  if (v_y.size() != frames) {
    throw std::invalid_argument("transverse current: " + std::to_string(frames) +
                                " position frames but " + std::to_string(v_y.size()) +
                                " velocity frames");
  }
  const std::size_t particles = x.front().size();
  if (particles == 0) throw std::invalid_argument("transverse current: frames hold no particles");
  for (std::size_t f = 0; f < frames; ++f) {
    if (x[f].size() != particles || v_y[f].size() != particles) {
      throw std::invalid_argument("transverse current: frame " + std::to_string(f) +
                                  " does not hold " + std::to_string(particles) + " particles");
    }
  }
  if (!(frame_interval > 0.0)) {
    throw std::invalid_argument("transverse current: frame_interval = " +
                                std::to_string(frame_interval) + " is not positive");
  }
  if (!(L_x > 0.0)) {
    throw std::invalid_argument("transverse current: L_x = " + std::to_string(L_x) +
                                " is not positive");
  }
  const std::size_t max_lag = options.max_lag == 0 ? frames / 2 : options.max_lag;
  if (max_lag >= frames) {
    throw std::invalid_argument("transverse current: max_lag = " + std::to_string(max_lag) +
                                " needs more than " + std::to_string(frames) + " frames");
  }
  const std::size_t oversampling = options.oversampling == 0 ? 1 : options.oversampling;

  std::vector<TransverseCurrentMode> result;
  for (int n : options.modes) {
    if (n < 1)
      throw std::invalid_argument("transverse current: mode n = " + std::to_string(n) +
                                  " is not a positive integer");
    TransverseCurrentMode mode;
    mode.n = n;
    mode.k = 2.0 * std::numbers::pi * n / L_x;

    // j_perp(k, t) = sum_l v_{l,y} exp(-i k x_l) per frame.
    std::vector<std::complex<double>> current(frames);
    for (std::size_t f = 0; f < frames; ++f) {
      std::complex<double> sum = 0.0;
      for (std::size_t l = 0; l < particles; ++l) {
        sum += v_y[f][l] * std::polar(1.0, -mode.k * x[f][l]);
      }
      current[f] = sum;
    }
    const double prefactor = mode.k * mode.k / static_cast<double>(particles);
    mode.lag_time.resize(max_lag + 1);
    mode.correlation.resize(max_lag + 1);
    for (std::size_t m = 0; m <= max_lag; ++m) {
      double sum = 0.0;
      for (std::size_t f = 0; f + m < frames; ++f) {
        sum += (current[f + m] * std::conj(current[f])).real();
      }
      mode.lag_time[m] = frame_interval * static_cast<double>(m);
      mode.correlation[m] = prefactor * sum / static_cast<double>(frames - m);
    }

    fill_spectrum(mode, frame_interval, max_lag, oversampling, options.hann_window);
    result.push_back(std::move(mode));
  }
  return result;
}

std::vector<TransverseCurrentMode> transverse_current_spectra_from_currents(
    const std::vector<std::vector<std::vector<double>>>& seeds, std::size_t particles,
    double frame_interval, double L_x, const TransverseCurrentOptions& options) {
  if (seeds.empty()) throw std::invalid_argument("transverse current: no series");
  if (particles == 0) throw std::invalid_argument("transverse current: particles = 0");
  if (!(frame_interval > 0.0)) {
    throw std::invalid_argument("transverse current: frame_interval = " +
                                std::to_string(frame_interval) + " is not positive");
  }
  if (!(L_x > 0.0)) {
    throw std::invalid_argument("transverse current: L_x = " + std::to_string(L_x) +
                                " is not positive");
  }
  std::size_t shortest = seeds.front().size();
  const std::size_t components = seeds.front().empty() ? 0 : seeds.front().front().size();
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    shortest = std::min(shortest, seeds[s].size());
    for (std::size_t f = 0; f < seeds[s].size(); ++f) {
      if (seeds[s][f].size() != components) {
        throw std::invalid_argument("transverse current: series " + std::to_string(s) +
                                    " frame " + std::to_string(f) + " holds " +
                                    std::to_string(seeds[s][f].size()) + " values, expected " +
                                    std::to_string(components));
      }
    }
  }
  if (shortest < 2) throw std::invalid_argument("transverse current: needs at least 2 frames");
  const std::size_t max_lag = options.max_lag == 0 ? shortest / 2 : options.max_lag;
  if (max_lag >= shortest) {
    throw std::invalid_argument("transverse current: max_lag = " + std::to_string(max_lag) +
                                " needs more than " + std::to_string(shortest) + " frames");
  }
  const std::size_t oversampling = options.oversampling == 0 ? 1 : options.oversampling;

  std::vector<TransverseCurrentMode> result;
  for (int n : options.modes) {
    if (n < 1 || 2 * static_cast<std::size_t>(n) > components) {
      throw std::invalid_argument("transverse current: mode n = " + std::to_string(n) +
                                  " is not among the " + std::to_string(components / 2) +
                                  " sampled modes");
    }
    TransverseCurrentMode mode;
    mode.n = n;
    mode.k = 2.0 * std::numbers::pi * n / L_x;
    const std::size_t re = 2 * static_cast<std::size_t>(n - 1);
    const double prefactor = mode.k * mode.k / static_cast<double>(particles);
    mode.lag_time.resize(max_lag + 1);
    mode.correlation.resize(max_lag + 1);
    for (std::size_t m = 0; m <= max_lag; ++m) {
      double sum = 0.0;
      std::size_t origins = 0;
      for (const auto& series : seeds) {
        for (std::size_t f = 0; f + m < series.size(); ++f) {
          const std::complex<double> later(series[f + m][re], series[f + m][re + 1]);
          const std::complex<double> origin(series[f][re], series[f][re + 1]);
          sum += (later * std::conj(origin)).real();
          ++origins;
        }
      }
      mode.lag_time[m] = frame_interval * static_cast<double>(m);
      mode.correlation[m] = prefactor * sum / static_cast<double>(origins);
    }
    fill_spectrum(mode, frame_interval, max_lag, oversampling, options.hann_window);
    result.push_back(std::move(mode));
  }
  return result;
}

ShearWaveSpeed shear_wave_speed(const std::vector<TransverseCurrentMode>& modes) {
  ShearWaveSpeed speed;
  for (const auto& mode : modes) {
    if (!mode.peak_frequency) continue;
    speed.k.push_back(mode.k);
    speed.nu.push_back(*mode.peak_frequency);
  }
  if (speed.k.empty()) {
    throw std::invalid_argument("shear_wave_speed: no mode has a propagating peak in C_T(k, nu)");
  }
  const LinearFit fit = fit_line_through_origin(speed.k, speed.nu);
  speed.u_s = fit.slope;
  speed.standard_error = fit.slope_error;
  return speed;
}

ShearWaveSpeed shear_wave_speed_from_current(const std::vector<std::vector<double>>& x,
                                             const std::vector<std::vector<double>>& v_y,
                                             double frame_interval, double L_x,
                                             const TransverseCurrentOptions& options) {
  return shear_wave_speed(transverse_current_spectra(x, v_y, frame_interval, L_x, options));
}

double areal_mass_density(double total_mass, double area) {
  if (!(area > 0.0)) {
    throw std::invalid_argument("areal_mass_density: area = " + std::to_string(area) +
                                " is not positive");
  }
  return total_mass / area;
}

double shear_wave_speed_from_modulus(double shear_modulus, double density) {
  if (!(shear_modulus >= 0.0)) {
    throw std::invalid_argument(
        "shear_wave_speed_from_modulus: G = " + std::to_string(shear_modulus) + " is negative");
  }
  if (!(density > 0.0)) {
    throw std::invalid_argument("shear_wave_speed_from_modulus: rho = " + std::to_string(density) +
                                " is not positive");
  }
  return std::sqrt(shear_modulus / density);
}

double shear_wave_transit_time(double L_y, double shear_wave_speed) {
  if (!(shear_wave_speed > 0.0)) {
    throw std::invalid_argument(
        "shear_wave_transit_time: u_s = " + std::to_string(shear_wave_speed) + " is not positive");
  }
  return 2.0 * L_y / shear_wave_speed;
}

}  // namespace shearflow::analysis
