#include "analysis/shear_wave.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace shearflow::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// exp(-gamma t) [A cos(omega t) + B sin(omega t)], parameters p = (A, B, omega, gamma).
double damped_cosine(const Eigen::Vector4d& p, double t) {
  return std::exp(-p[3] * t) * (p[0] * std::cos(p[2] * t) + p[1] * std::sin(p[2] * t));
}

double residual_sum(const Eigen::Vector4d& p, const std::vector<double>& t,
                    const std::vector<double>& c, std::size_t points) {
  double rss = 0.0;
  for (std::size_t m = 0; m < points; ++m) {
    const double r = c[m] - damped_cosine(p, t[m]);
    rss += r * r;
  }
  return rss;
}

// The best point of a coarse grid, omega in [0.6, 1.6] omega_0 and gamma = 0 or in
// [0.005, 1] omega_0 (log-spaced), each with the amplitudes A, B that minimise the
// residual for it (the model is linear in them).
Eigen::Vector4d grid_start(double omega_0, const std::vector<double>& t,
                           const std::vector<double>& c, std::size_t points) {
  constexpr int kOmegas = 41, kGammas = 13;
  std::vector<double> envelope(kGammas * points), gammas(kGammas);
  for (int j = 0; j < kGammas; ++j) {
    gammas[j] = j == 0 ? 0.0 : omega_0 * 0.005 * std::pow(200.0, (j - 1) / (kGammas - 2.0));
    for (std::size_t m = 0; m < points; ++m) envelope[j * points + m] = std::exp(-gammas[j] * t[m]);
  }
  const Eigen::Map<const Eigen::VectorXd> target(c.data(), static_cast<Eigen::Index>(points));
  Eigen::Vector4d best(1.0, 0.0, omega_0, 0.0);
  double best_rss = std::numeric_limits<double>::infinity();
  std::vector<double> cosine(points), sine(points);
  Eigen::MatrixXd basis(static_cast<Eigen::Index>(points), 2);
  for (int i = 0; i < kOmegas; ++i) {
    const double omega = omega_0 * (0.6 + 0.025 * i);
    for (std::size_t m = 0; m < points; ++m) {
      cosine[m] = std::cos(omega * t[m]);
      sine[m] = std::sin(omega * t[m]);
    }
    for (int j = 0; j < kGammas; ++j) {
      for (std::size_t m = 0; m < points; ++m) {
        const auto row = static_cast<Eigen::Index>(m);
        basis(row, 0) = envelope[j * points + m] * cosine[m];
        basis(row, 1) = envelope[j * points + m] * sine[m];
      }
      // The least-squares amplitudes by Householder QR of the two basis columns.
      const Eigen::Vector2d amplitudes = basis.householderQr().solve(target);
      const double rss = (target - basis * amplitudes).squaredNorm();
      if (rss < best_rss) {
        best_rss = rss;
        best = Eigen::Vector4d(amplitudes[0], amplitudes[1], omega, gammas[j]);
      }
    }
  }
  return best;
}

// Levenberg-Marquardt from p over the first `points` lags, gamma kept >= 0; returns the
// residual and leaves the Gauss-Newton matrix J^T J at the solution in `curvature`.
double levenberg_marquardt(Eigen::Vector4d& p, const std::vector<double>& t,
                           const std::vector<double>& c, std::size_t points,
                           Eigen::Matrix4d& curvature) {
  double rss = residual_sum(p, t, c, points);
  double lambda = 1e-3;
  auto normal_equations = [&](const Eigen::Vector4d& q, Eigen::Matrix4d& jtj,
                              Eigen::Vector4d& jtr) {
    jtj.setZero();
    jtr.setZero();
    for (std::size_t m = 0; m < points; ++m) {
      const double envelope = std::exp(-q[3] * t[m]);
      const double cosine = std::cos(q[2] * t[m]), sine = std::sin(q[2] * t[m]);
      const double f = envelope * (q[0] * cosine + q[1] * sine);
      const Eigen::Vector4d gradient(envelope * cosine, envelope * sine,
                                     envelope * t[m] * (q[1] * cosine - q[0] * sine), -t[m] * f);
      jtj += gradient * gradient.transpose();
      jtr += gradient * (c[m] - f);
    }
  };
  Eigen::Matrix4d jtj;
  Eigen::Vector4d jtr;
  for (int iteration = 0; iteration < 200; ++iteration) {
    normal_equations(p, jtj, jtr);
    bool improved = false;
    while (lambda < 1e12) {
      Eigen::Matrix4d damped = jtj;
      damped.diagonal() *= 1.0 + lambda;
      Eigen::Vector4d trial = p + damped.ldlt().solve(jtr);
      trial[3] = std::max(trial[3], 0.0);
      const double trial_rss = residual_sum(trial, t, c, points);
      if (std::isfinite(trial_rss) && trial_rss < rss) {
        const double change = (rss - trial_rss) / std::max(rss, 1e-300);
        p = trial;
        rss = trial_rss;
        lambda = std::max(lambda / 3.0, 1e-12);
        improved = change > 1e-12;
        break;
      }
      lambda *= 4.0;
    }
    if (!improved) break;
  }
  normal_equations(p, curvature, jtr);
  return rss;
}

// C_T(k, nu) of a mode whose C_T(k, t) is filled, and its propagating peak:
// C_T(k, nu) = dt [C(0) + 2 sum_m w_m C(m) cos(nu m dt)], C even in t.
void fill_spectrum(TransverseCurrentMode& mode, double frame_interval, std::size_t max_lag,
                   std::size_t oversampling, bool hann_window) {
  std::vector<double> tapered(max_lag + 1);
  for (std::size_t m = 0; m <= max_lag; ++m) {
    const double w = hann_window ? 0.5 * (1.0 + std::cos(std::numbers::pi * static_cast<double>(m) /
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

std::optional<DampedOscillation> fit_damped_oscillation(const std::vector<double>& lag_time,
                                                        const std::vector<double>& correlation,
                                                        const DampedOscillationOptions& options) {
  if (lag_time.size() != correlation.size()) {
    throw std::invalid_argument("fit_damped_oscillation: " + std::to_string(lag_time.size()) +
                                " lag times but " + std::to_string(correlation.size()) +
                                " correlation values");
  }
  if (!(options.fit_periods > 0.0)) {
    throw std::invalid_argument("fit_damped_oscillation: fit_periods = " +
                                std::to_string(options.fit_periods) + " is not positive");
  }
  const std::size_t lags = correlation.size();
  if (lags < 8 || !(correlation[0] > 0.0)) return std::nullopt;
  const double scale = correlation[0];
  std::vector<double> c(lags);
  for (std::size_t m = 0; m < lags; ++m) c[m] = correlation[m] / scale;

  // Start: a cosine through the first zero of C(t), C(t_0) = 0 at omega t_0 = pi / 2.
  std::size_t zero = 1;
  while (zero < lags && c[zero] > 0.0) ++zero;
  if (zero == lags) return std::nullopt;
  const double t_zero = lag_time[zero - 1] + (lag_time[zero] - lag_time[zero - 1]) * c[zero - 1] /
                                                 (c[zero - 1] - c[zero]);
  const double lag_step = lag_time[1] - lag_time[0];
  Eigen::Vector4d p(1.0, 0.0, 0.5 * std::numbers::pi / t_zero, 0.0);
  Eigen::Matrix4d curvature;
  double rss = 0.0;
  std::size_t points = 0;
  for (int pass = 0; pass < 4; ++pass) {
    const double omega = p[2];
    if (!(omega > 0.0) || omega * lag_step > 0.5 * std::numbers::pi) return std::nullopt;
    const double fit_time = options.fit_periods * 2.0 * std::numbers::pi / omega;
    std::size_t window = 0;
    while (window < lags && lag_time[window] <= fit_time) ++window;
    if (window < 8) return std::nullopt;
    if (window == points) break;
    points = window;
    if (pass == 0) p = grid_start(omega, lag_time, c, points);
    rss = levenberg_marquardt(p, lag_time, c, points, curvature);
  }
  if (!(p[2] > 0.0) || !std::isfinite(rss) || !(p[3] < p[2])) return std::nullopt;

  DampedOscillation fit;
  fit.omega = p[2];
  fit.gamma = p[3];
  fit.cosine_amplitude = scale * p[0];
  fit.sine_amplitude = scale * p[1];
  fit.fit_time = lag_time[points - 1];
  const double variance = rss / static_cast<double>(points - 4);
  const Eigen::FullPivLU<Eigen::Matrix4d> lu(curvature);
  fit.omega_error = lu.isInvertible() ? std::sqrt(variance * lu.inverse()(2, 2)) : kNaN;
  return fit;
}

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
    mode.oscillation = fit_damped_oscillation(mode.lag_time, mode.correlation, options.oscillation);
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
        throw std::invalid_argument("transverse current: series " + std::to_string(s) + " frame " +
                                    std::to_string(f) + " holds " +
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
    // Per series: sums of j(t0 + t) j*(t0) over its time origins, and their number.
    std::vector<std::vector<double>> sums(seeds.size(), std::vector<double>(max_lag + 1, 0.0));
    std::vector<std::vector<double>> origins(seeds.size(), std::vector<double>(max_lag + 1, 0.0));
    for (std::size_t s = 0; s < seeds.size(); ++s) {
      const auto& series = seeds[s];
      for (std::size_t m = 0; m <= max_lag; ++m) {
        for (std::size_t f = 0; f + m < series.size(); ++f) {
          const std::complex<double> later(series[f + m][re], series[f + m][re + 1]);
          const std::complex<double> origin(series[f][re], series[f][re + 1]);
          sums[s][m] += (later * std::conj(origin)).real();
        }
        origins[s][m] = static_cast<double>(series.size() - std::min(series.size(), m));
      }
    }
    // C_T(k, t) over every series but `left_out` (none when left_out = seeds.size()).
    auto correlation = [&](std::size_t left_out) {
      std::vector<double> c(max_lag + 1);
      for (std::size_t m = 0; m <= max_lag; ++m) {
        double sum = 0.0, count = 0.0;
        for (std::size_t s = 0; s < seeds.size(); ++s) {
          if (s == left_out) continue;
          sum += sums[s][m];
          count += origins[s][m];
        }
        c[m] = prefactor * sum / count;
      }
      return c;
    };
    mode.lag_time.resize(max_lag + 1);
    for (std::size_t m = 0; m <= max_lag; ++m) {
      mode.lag_time[m] = frame_interval * static_cast<double>(m);
    }
    mode.correlation = correlation(seeds.size());
    fill_spectrum(mode, frame_interval, max_lag, oversampling, options.hann_window);
    mode.oscillation = fit_damped_oscillation(mode.lag_time, mode.correlation, options.oscillation);
    if (mode.oscillation && seeds.size() > 1) {
      // Delete-one-series jackknife of omega: the series are independent packings.
      std::vector<double> succeeded;
      for (std::size_t s = 0; s < seeds.size(); ++s) {
        const auto refit =
            fit_damped_oscillation(mode.lag_time, correlation(s), options.oscillation);
        mode.oscillation->replicate_omega.push_back(refit ? refit->omega : kNaN);
        if (refit) succeeded.push_back(refit->omega);
      }
      if (succeeded.size() > 1) mode.oscillation->omega_error = jackknife_error(succeeded);
    }
    result.push_back(std::move(mode));
  }
  return result;
}

ShearWaveSpeed shear_wave_speed(const std::vector<TransverseCurrentMode>& modes,
                                const DispersionOptions& options) {
  if (!(options.linear_tolerance > 0.0)) {
    throw std::invalid_argument("shear_wave_speed: linear_tolerance = " +
                                std::to_string(options.linear_tolerance) + " is not positive");
  }
  if (!(options.linear_sigmas >= 0.0)) {
    throw std::invalid_argument("shear_wave_speed: linear_sigmas = " +
                                std::to_string(options.linear_sigmas) + " is negative");
  }
  std::vector<const TransverseCurrentMode*> fitted;
  for (const auto& mode : modes) {
    if (mode.oscillation) fitted.push_back(&mode);
  }
  if (fitted.empty()) {
    throw std::invalid_argument(
        "shear_wave_speed: no mode has a propagating (damped) oscillation in C_T(k, t)");
  }
  std::sort(fitted.begin(), fitted.end(), [](const auto* a, const auto* b) { return a->k < b->k; });

  // The linear part: nu / k close to the smallest k's.
  const DampedOscillation& first = *fitted.front()->oscillation;
  const double reference = first.omega / fitted.front()->k;
  const double reference_error = first.omega_error / fitted.front()->k;
  ShearWaveSpeed speed;
  for (const auto* mode : fitted) {
    const double ratio = mode->oscillation->omega / mode->k;
    const double ratio_error = mode->oscillation->omega_error / mode->k;
    const double allowed =
        std::max(options.linear_tolerance * reference,
                 options.linear_sigmas *
                     std::sqrt(ratio_error * ratio_error + reference_error * reference_error));
    if (mode != fitted.front() && !(std::abs(ratio - reference) <= allowed)) break;
    speed.n.push_back(mode->n);
    speed.k.push_back(mode->k);
    speed.nu.push_back(mode->oscillation->omega);
    speed.nu_error.push_back(mode->oscillation->omega_error);
  }

  const std::size_t used = speed.k.size();
  bool weighted = true;
  std::vector<double> weights;
  for (double error : speed.nu_error) {
    weighted = weighted && std::isfinite(error) && error > 0.0;
    weights.push_back(weighted ? 1.0 / (error * error) : 0.0);
  }
  if (!weighted) weights.clear();
  const LinearFit fit = fit_line_through_origin(speed.k, speed.nu, weights);
  speed.u_s = fit.slope;
  speed.reduced_chi_squared =
      weighted && used > 1 ? fit.residual_sum_of_squares / static_cast<double>(used - 1) : kNaN;
  // Jackknife: the same weighted fit to each left-out series' frequencies.
  const std::size_t series = fitted.front()->oscillation->replicate_omega.size();
  bool jackknife = series > 1;
  for (std::size_t i = 0; i < used && jackknife; ++i) {
    const auto& replicate = fitted[i]->oscillation->replicate_omega;
    jackknife = replicate.size() == series &&
                std::all_of(replicate.begin(), replicate.end(),
                            [](double omega) { return std::isfinite(omega); });
  }
  if (jackknife) {
    std::vector<double> slopes;
    for (std::size_t s = 0; s < series; ++s) {
      std::vector<double> nu;
      for (std::size_t i = 0; i < used; ++i) {
        nu.push_back(fitted[i]->oscillation->replicate_omega[s]);
      }
      slopes.push_back(fit_line_through_origin(speed.k, nu, weights).slope);
    }
    speed.standard_error = jackknife_error(slopes);
    speed.replicates = series;
  } else if (weighted) {
    double information = 0.0;
    for (std::size_t i = 0; i < used; ++i) information += weights[i] * speed.k[i] * speed.k[i];
    const double birge = used > 1 ? std::max(1.0, std::sqrt(speed.reduced_chi_squared)) : 1.0;
    speed.standard_error = birge / std::sqrt(information);
  } else {
    speed.standard_error = used > 1 ? fit.slope_error : speed.nu_error.front() / speed.k.front();
  }
  return speed;
}

ShearWaveSpeed shear_wave_speed_from_current(const std::vector<std::vector<double>>& x,
                                             const std::vector<std::vector<double>>& v_y,
                                             double frame_interval, double L_x,
                                             const TransverseCurrentOptions& options,
                                             const DispersionOptions& dispersion) {
  return shear_wave_speed(transverse_current_spectra(x, v_y, frame_interval, L_x, options),
                          dispersion);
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
