#include "analysis/shear_wave.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <iostream>
#include <numbers>
#include <random>

namespace shearflow::analysis {
namespace {

// Particles on a chain carrying transverse waves v_y = a_n sin(k_n x - c k_n t + p_n) of
// a single speed c: each C_T(k_n, nu) peaks at nu = c k_n, so u_s = c.
TEST(ShearWaveSpeed, TransverseWaveOnAChainGivesItsSpeed) {
  const double L_x = 20.0, c = 1.3, dt = 0.1;
  const std::size_t particles = 64, frames = 4000;
  const std::array<double, 3> amplitude = {0.02, 0.01, 0.015}, phase = {0.3, 1.7, -2.0};
  std::vector<std::vector<double>> x(frames), v_y(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = dt * static_cast<double>(f);
    for (std::size_t l = 0; l < particles; ++l) {
      const double xl = L_x * static_cast<double>(l) / static_cast<double>(particles);
      double v = 0.0;
      for (int n = 1; n <= 3; ++n) {
        const double k = 2.0 * std::numbers::pi * n / L_x;
        v += amplitude[n - 1] * std::sin(k * xl - c * k * t + phase[n - 1]);
      }
      x[f].push_back(xl);
      v_y[f].push_back(v);
    }
  }
  const auto modes = transverse_current_spectra(x, v_y, dt, L_x);
  ASSERT_EQ(modes.size(), 3u);
  for (const auto& mode : modes) {
    // C_T(k, 0) = (k^2 / N) |N a / 2|^2 for a single travelling wave.
    const double a = amplitude[mode.n - 1];
    EXPECT_NEAR(mode.correlation[0], mode.k * mode.k * particles * a * a / 4.0,
                1e-9 * mode.correlation[0]);
    ASSERT_TRUE(mode.peak_frequency.has_value());
    EXPECT_NEAR(*mode.peak_frequency, c * mode.k, 2e-3 * c * mode.k);
  }
  const ShearWaveSpeed speed = shear_wave_speed(modes);
  EXPECT_NEAR(speed.u_s, c, 2e-3 * c);
  EXPECT_EQ(speed.k.size(), 3u);
}

// The sampled currents of the shear_wave protocol give the same C_T as the frames they
// come from, and split into two series (two "seeds") they give the same wave speed.
TEST(ShearWaveSpeed, CurrentSeriesGiveTheSpectraOfTheirFrames) {
  const double L_x = 20.0, c = 0.8, dt = 0.1;
  const std::size_t particles = 48, frames = 3000;
  std::vector<std::vector<double>> x(frames), v_y(frames), currents(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = dt * static_cast<double>(f);
    for (std::size_t l = 0; l < particles; ++l) {
      const double xl = L_x * (static_cast<double>(l) + 0.3 * std::sin(1.0 * l)) / particles;
      double v = 0.0;
      for (int n = 1; n <= 3; ++n) {
        const double k = 2.0 * std::numbers::pi * n / L_x;
        v += 0.01 / n * std::sin(k * xl - c * k * t + 0.5 * n);
      }
      x[f].push_back(xl);
      v_y[f].push_back(v);
    }
    for (int n = 1; n <= 3; ++n) {
      const double k = 2.0 * std::numbers::pi * n / L_x;
      std::complex<double> j = 0.0;
      for (std::size_t l = 0; l < particles; ++l) j += v_y[f][l] * std::polar(1.0, -k * x[f][l]);
      currents[f].push_back(j.real());
      currents[f].push_back(j.imag());
    }
  }
  const auto from_frames = transverse_current_spectra(x, v_y, dt, L_x);
  const auto from_currents =
      transverse_current_spectra_from_currents({currents}, particles, dt, L_x);
  ASSERT_EQ(from_currents.size(), from_frames.size());
  for (std::size_t i = 0; i < from_frames.size(); ++i) {
    ASSERT_EQ(from_currents[i].correlation.size(), from_frames[i].correlation.size());
    for (std::size_t m = 0; m < from_frames[i].correlation.size(); ++m) {
      EXPECT_NEAR(from_currents[i].correlation[m], from_frames[i].correlation[m],
                  1e-9 * std::abs(from_frames[i].correlation[0]));
    }
    ASSERT_TRUE(from_currents[i].peak_frequency.has_value());
    EXPECT_NEAR(*from_currents[i].peak_frequency, *from_frames[i].peak_frequency, 1e-9);
  }
  const std::vector<std::vector<double>> first(currents.begin(), currents.begin() + frames / 2);
  const std::vector<std::vector<double>> second(currents.begin() + frames / 2, currents.end());
  const ShearWaveSpeed speed = shear_wave_speed(
      transverse_current_spectra_from_currents({first, second}, particles, dt, L_x));
  EXPECT_NEAR(speed.u_s, c, 5e-3 * c);  // shorter lags: a coarser frequency grid
}

TEST(ShearWaveSpeed, CurrentSeriesRefuseAModeThatWasNotSampled) {
  const std::vector<std::vector<double>> series(10, std::vector<double>{1.0, 0.0});
  EXPECT_THROW(transverse_current_spectra_from_currents({series}, 10, 0.1, 5.0),
               std::invalid_argument);  // default modes 1..3, only n = 1 sampled
}

// A triangular lattice of harmonic springs (stiffness K, spacing a, mass m) has the static
// shear modulus G = sqrt(3) K / 4 and mass per area rho = 2 m / (sqrt(3) a^2), so
// sqrt(G / rho) = a sqrt(3 K / 8 m); its transverse branch along a row is exactly
// nu(k) = sqrt(6 K / m) sin(k a / 4).
class TriangularLattice : public ::testing::Test {
 protected:
  static constexpr int kColumns = 16, kRows = 16;
  static constexpr double kA = 1.0, kK = 1.0, kM = 1.0;

  void SetUp() override {
    L_x = kColumns * kA;
    L_y = kRows * kA * std::sqrt(3.0) / 2.0;
    for (int r = 0; r < kRows; ++r) {
      for (int c = 0; c < kColumns; ++c) {
        x.push_back((c + 0.5 * (r % 2)) * kA);
        y.push_back(r * kA * std::sqrt(3.0) / 2.0);
      }
    }
    auto site = [](int c, int r) {
      return ((r + kRows) % kRows) * kColumns + (c + kColumns) % kColumns;
    };
    for (int r = 0; r < kRows; ++r) {
      for (int c = 0; c < kColumns; ++c) {
        const int up_left = r % 2 == 0 ? c - 1 : c;
        bonds.push_back({site(c, r), site(c + 1, r)});
        bonds.push_back({site(c, r), site(up_left, r + 1)});
        bonds.push_back({site(c, r), site(up_left + 1, r + 1)});
      }
    }
  }

  // Minimum-image separation of j from i in the doubly periodic box.
  std::array<double, 2> separation(int i, int j, const std::vector<double>& px,
                                   const std::vector<double>& py) const {
    double dx = px[j] - px[i], dy = py[j] - py[i];
    dx -= L_x * std::round(dx / L_x);
    dy -= L_y * std::round(dy / L_y);
    return {dx, dy};
  }

  double L_x = 0.0, L_y = 0.0;
  std::vector<double> x, y;
  std::vector<std::array<int, 2>> bonds;
};

TEST_F(TriangularLattice, AffineShearEnergyGivesTheAnalyticModulus) {
  // E(gamma) = A G gamma^2 / 2 for bond vectors d -> (d_x + gamma d_y, d_y).
  const double gamma = 1e-4;
  double energy = 0.0;
  for (const auto& [i, j] : bonds) {
    const auto d = separation(i, j, x, y);
    const double stretched = std::hypot(d[0] + gamma * d[1], d[1]);
    energy += 0.5 * kK * (stretched - kA) * (stretched - kA);
  }
  const double G = 2.0 * energy / (L_x * L_y * gamma * gamma);
  EXPECT_NEAR(G, std::sqrt(3.0) * kK / 4.0, 1e-3 * G);

  const double rho = areal_mass_density(kM * x.size(), L_x * L_y);
  EXPECT_NEAR(rho, 2.0 * kM / (std::sqrt(3.0) * kA * kA), 1e-12);
  EXPECT_NEAR(shear_wave_speed_from_modulus(G, rho), kA * std::sqrt(3.0 * kK / (8.0 * kM)), 1e-3);
}

TEST_F(TriangularLattice, TransverseCurrentDispersionMatchesSqrtGOverRho) {
  // Velocity Verlet with small random velocities: every mode rings harmonically.
  const std::size_t n = x.size();
  std::vector<double> px = x, py = y, vx(n), vy(n), fx(n), fy(n);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 0.01);
  double mean_vx = 0.0, mean_vy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] = gauss(rng);
    vy[i] = gauss(rng);
    mean_vx += vx[i] / n;
    mean_vy += vy[i] / n;
  }
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] -= mean_vx;
    vy[i] -= mean_vy;
  }
  auto forces = [&] {
    std::fill(fx.begin(), fx.end(), 0.0);
    std::fill(fy.begin(), fy.end(), 0.0);
    for (const auto& [i, j] : bonds) {
      const auto d = separation(i, j, px, py);
      const double r = std::hypot(d[0], d[1]);
      const double f = kK * (r - kA) / r;  // pulls i towards j when stretched
      fx[i] += f * d[0];
      fy[i] += f * d[1];
      fx[j] -= f * d[0];
      fy[j] -= f * d[1];
    }
  };
  const double dt = 0.02, frame_interval = 0.5;
  const std::size_t steps_per_frame = 25, frames = 4000;
  std::vector<std::vector<double>> frame_x, frame_vy;
  forces();
  for (std::size_t f = 0; f < frames; ++f) {
    frame_x.push_back(px);
    frame_vy.push_back(vy);
    for (std::size_t s = 0; s < steps_per_frame; ++s) {
      for (std::size_t i = 0; i < n; ++i) {
        vx[i] += 0.5 * dt * fx[i] / kM;
        vy[i] += 0.5 * dt * fy[i] / kM;
        px[i] += dt * vx[i];
        py[i] += dt * vy[i];
      }
      forces();
      for (std::size_t i = 0; i < n; ++i) {
        vx[i] += 0.5 * dt * fx[i] / kM;
        vy[i] += 0.5 * dt * fy[i] / kM;
      }
    }
  }

  TransverseCurrentOptions options;
  options.modes = {1, 2, 3};
  const auto modes = transverse_current_spectra(frame_x, frame_vy, frame_interval, L_x, options);
  for (const auto& mode : modes) {
    ASSERT_TRUE(mode.peak_frequency.has_value()) << "mode " << mode.n;
    const double exact = std::sqrt(6.0 * kK / kM) * std::sin(mode.k * kA / 4.0);
    EXPECT_NEAR(*mode.peak_frequency, exact, 5e-3 * exact) << "mode " << mode.n;
  }
  // The two longest waves: lattice dispersion lowers nu / k by < 0.7%; tolerance 1%.
  options.modes = {1, 2};
  const ShearWaveSpeed speed =
      shear_wave_speed_from_current(frame_x, frame_vy, frame_interval, L_x, options);
  const double expected = kA * std::sqrt(3.0 * kK / (8.0 * kM));
  EXPECT_NEAR(speed.u_s, expected, 0.01 * expected);
}

// One spectral line of j_perp(k, t): a complex Ornstein-Uhlenbeck process rotating at
// omega (sign = direction of travel) and decaying at gamma, stationary variance `power`;
// gamma = 0 is an undamped normal mode of fixed random amplitude.
struct Line {
  double omega = 0.0;
  double gamma = 0.0;
  double power = 1.0;
};

// Sampled currents (Re j_1, Im j_1, ...) of one series: mode n carries the sum of its lines.
std::vector<std::vector<double>> synthetic_currents(const std::vector<std::vector<Line>>& modes,
                                                    std::size_t frames, double dt,
                                                    std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, std::sqrt(0.5));
  std::vector<std::vector<double>> series(frames, std::vector<double>(2 * modes.size(), 0.0));
  for (std::size_t n = 0; n < modes.size(); ++n) {
    for (const Line& line : modes[n]) {
      const std::complex<double> step =
          std::exp(std::complex<double>(-line.gamma, line.omega) * dt);
      const double kick = std::sqrt(line.power * (1.0 - std::exp(-2.0 * line.gamma * dt)));
      std::complex<double> z = std::sqrt(line.power) * std::complex<double>(gauss(rng), gauss(rng));
      for (std::size_t f = 0; f < frames; ++f) {
        series[f][2 * n] += z.real();
        series[f][2 * n + 1] += z.imag();
        z = step * z + kick * std::complex<double>(gauss(rng), gauss(rng));
      }
    }
  }
  return series;
}

// The shear-wave protocol's box at aspect 1 (L_x = 72.7, frames 1 apart, 2000 of them):
// k_n = 2 pi n / L_x, and a shear wave of speed u_s = 0.3.
constexpr double kBoxLength = 72.7, kTrueSpeed = 0.3, kFrameInterval = 1.0;
constexpr std::size_t kFrames = 2000;
double wave_number(int n) {
  return 2.0 * std::numbers::pi * n / kBoxLength;
}

// The old estimator, for comparison: peaks of C_T(k, nu), a line through the origin.
double peak_speed(const std::vector<TransverseCurrentMode>& modes) {
  std::vector<double> k, nu;
  for (const auto& mode : modes) {
    if (!mode.peak_frequency) continue;
    k.push_back(mode.k);
    nu.push_back(*mode.peak_frequency);
  }
  return fit_line_through_origin(k, nu).slope;
}

TEST(DampedOscillation, FitRecoversFrequencyAndDampingOfAnExactLine) {
  std::vector<double> t, c;
  for (int m = 0; m <= 400; ++m) {
    t.push_back(0.5 * m);
    c.push_back(2e-7 * std::exp(-0.01 * t.back()) *
                (std::cos(0.2 * t.back()) + 0.05 * std::sin(0.2 * t.back())));
  }
  const auto fit = fit_damped_oscillation(t, c);
  ASSERT_TRUE(fit.has_value());
  EXPECT_NEAR(fit->omega, 0.2, 1e-9);
  EXPECT_NEAR(fit->gamma, 0.01, 1e-9);
  EXPECT_NEAR(fit->cosine_amplitude, 2e-7, 1e-15);
  EXPECT_NEAR(fit->sine_amplitude, 1e-8, 1e-15);
  // Window: two periods, 4 pi / 0.2 = 62.8.
  EXPECT_NEAR(fit->fit_time, 62.5, 1e-12);
}

TEST(DampedOscillation, RefusesAnOverdampedOrUnresolvedCorrelation) {
  std::vector<double> t, decaying, fast;
  for (int m = 0; m <= 200; ++m) {
    t.push_back(m);
    decaying.push_back(std::exp(-0.05 * m));  // never changes sign
    fast.push_back(std::cos(2.5 * m));        // fewer than 4 lags a period
  }
  EXPECT_FALSE(fit_damped_oscillation(t, decaying).has_value());
  EXPECT_FALSE(fit_damped_oscillation(t, fast).has_value());
  EXPECT_THROW(fit_damped_oscillation(t, std::vector<double>(3, 1.0)), std::invalid_argument);
  EXPECT_THROW(fit_damped_oscillation(t, fast, {.fit_periods = 0.0}), std::invalid_argument);
}

// Damped lines omega = u_s k, gamma = 0.1 omega for n = 1..3, and a dispersion bending
// down (nu / k 20-40 % low) for n = 4..6; 12 independent series (packings) of noisy
// currents. Each of 10 noise realisations takes the linear part n = 1..3 alone and gives
// u_s within 5 % of 0.3 and within 3 of its standard errors (a jackknife over 12 series:
// 11 degrees of freedom), and the stated errors match the scatter of the 10 estimates.
TEST(ShearWaveSpeed, DampedLinesOfKnownDispersionGiveTheirSpeed) {
  const std::array<double, 6> bend = {1.0, 1.0, 1.0, 0.8, 0.7, 0.6};
  TransverseCurrentOptions options;
  options.modes = {1, 2, 3, 4, 5, 6};
  std::vector<double> estimates, errors, pulls;
  for (std::uint64_t realisation = 1; realisation <= 10; ++realisation) {
    std::mt19937_64 rng(realisation);
    std::vector<std::vector<std::vector<double>>> seeds;
    for (int s = 0; s < 12; ++s) {
      std::vector<std::vector<Line>> modes;
      for (int n = 1; n <= 6; ++n) {
        const double omega = kTrueSpeed * wave_number(n) * bend[n - 1];
        modes.push_back({{omega, 0.1 * omega, 1.0}, {-omega, 0.1 * omega, 1.0}});
      }
      seeds.push_back(synthetic_currents(modes, kFrames, kFrameInterval, rng));
    }
    const ShearWaveSpeed speed = shear_wave_speed(
        transverse_current_spectra_from_currents(seeds, 1000, kFrameInterval, kBoxLength, options));
    EXPECT_EQ(speed.n, (std::vector<int>{1, 2, 3})) << "realisation " << realisation;
    EXPECT_EQ(speed.replicates, 12u);
    EXPECT_NEAR(speed.u_s, kTrueSpeed, 0.05 * kTrueSpeed) << "realisation " << realisation;
    EXPECT_NEAR(speed.u_s, kTrueSpeed, 3.0 * speed.standard_error) << "realisation " << realisation;
    estimates.push_back(speed.u_s);
    errors.push_back(speed.standard_error);
    pulls.push_back((speed.u_s - kTrueSpeed) / speed.standard_error);
  }
  const Estimate scatter = mean_with_error(estimates);
  const double typical_error = mean_with_error(errors).mean;
  const double spread = scatter.standard_error * std::sqrt(10.0);
  double pull_squares = 0.0;
  for (double pull : pulls) pull_squares += pull * pull;
  std::cout << "u_s over 10 realisations: " << scatter.mean << ", rms spread " << spread
            << ", mean stated error " << typical_error << ", rms pull "
            << std::sqrt(pull_squares / 10.0) << "\n";
  // Errors neither far below nor far above the realised spread: 10 estimates fix the
  // spread to about 25 %, so a factor 1.6 either way.
  EXPECT_GT(typical_error, spread / 1.6);
  EXPECT_LT(typical_error, spread * 1.6);
}

// An undamped harmonic packing: each k carries 5 undamped normal-mode lines spread 15 %
// around u_s k, their frequencies and weights drawn afresh for each packing (series).
// The strongest line, which the peak of C_T(k, nu) picks, jumps from realisation to
// realisation; the damped-oscillation fit follows the lines' weighted mean and stays
// within 5 % of u_s in each of 10 realisations of 4 packings.
TEST(ShearWaveSpeed, UndampedNormalModeLinesNoLongerMakeTheEstimateJump) {
  std::vector<double> fitted, peaked;
  for (std::uint64_t realisation = 1; realisation <= 10; ++realisation) {
    std::mt19937_64 rng(100 + realisation);
    std::uniform_real_distribution<double> offset(-0.15, 0.15);
    std::exponential_distribution<double> weight(1.0);
    std::vector<std::vector<std::vector<double>>> seeds;
    for (int s = 0; s < 4; ++s) {
      std::vector<std::vector<Line>> modes;
      for (int n = 1; n <= 3; ++n) {
        std::vector<Line> lines;
        for (int p = 0; p < 5; ++p) {
          const double omega = kTrueSpeed * wave_number(n) * (1.0 + offset(rng));
          lines.push_back({omega, 0.0, weight(rng)});
          lines.push_back({-omega, 0.0, weight(rng)});
        }
        modes.push_back(std::move(lines));
      }
      seeds.push_back(synthetic_currents(modes, kFrames, kFrameInterval, rng));
    }
    const auto modes =
        transverse_current_spectra_from_currents(seeds, 1000, kFrameInterval, kBoxLength);
    const ShearWaveSpeed speed = shear_wave_speed(modes);
    EXPECT_NEAR(speed.u_s, kTrueSpeed, 0.05 * kTrueSpeed) << "realisation " << realisation;
    EXPECT_NEAR(speed.u_s, kTrueSpeed, 3.0 * speed.standard_error) << "realisation " << realisation;
    fitted.push_back(speed.u_s);
    peaked.push_back(peak_speed(modes));
  }
  const auto [fitted_low, fitted_high] = std::minmax_element(fitted.begin(), fitted.end());
  const auto [peak_low, peak_high] = std::minmax_element(peaked.begin(), peaked.end());
  std::cout << "fit: " << *fitted_low << " .. " << *fitted_high << ", peak: " << *peak_low << " .. "
            << *peak_high << "\n";
  // The case is a hard one: the peak estimates spread over more than 10 % of u_s ...
  EXPECT_GT(*peak_high - *peak_low, 0.10 * kTrueSpeed);
  // ... while the fitted ones stay within a third of that.
  EXPECT_LT(*fitted_high - *fitted_low, (*peak_high - *peak_low) / 3.0);
}

TEST(ShearWaveSpeed, LinearPartEndsAtTheFirstKThatBends) {
  std::vector<TransverseCurrentMode> modes(4);
  const std::array<double, 4> ratio = {0.30, 0.29, 0.24, 0.30};  // n = 3 bends: stop there
  for (int i = 0; i < 4; ++i) {
    modes[i].n = i + 1;
    modes[i].k = 0.1 * (i + 1);
    DampedOscillation oscillation;
    oscillation.omega = ratio[i] * modes[i].k;
    oscillation.omega_error = 0.0002 * (i + 1);
    modes[i].oscillation = oscillation;
  }
  const ShearWaveSpeed speed = shear_wave_speed(modes);
  EXPECT_EQ(speed.n, (std::vector<int>{1, 2}));
  // Weighted: (0.1 * 0.03 / 4e-8 + 0.2 * 0.058 / 16e-8) / (0.01 / 4e-8 + 0.04 / 16e-8).
  const double slope = (0.003 / 4e-8 + 0.0116 / 16e-8) / (0.01 / 4e-8 + 0.04 / 16e-8);
  EXPECT_NEAR(speed.u_s, slope, 1e-12);
  // chi^2 over one degree of freedom exceeds 1: the error 1 / sqrt(sum k^2 / sigma^2) =
  // 1 / sqrt(0.5e6) is scaled up by sqrt(chi^2). No replicates: no jackknife.
  const double chi2 =
      std::pow(0.03 - 0.1 * slope, 2) / 4e-8 + std::pow(0.058 - 0.2 * slope, 2) / 16e-8;
  EXPECT_GT(chi2, 1.0);
  EXPECT_NEAR(speed.reduced_chi_squared, chi2, 1e-9 * chi2);
  EXPECT_NEAR(speed.standard_error, std::sqrt(chi2 / 0.5e6), 1e-12);
  EXPECT_EQ(speed.replicates, 0u);
  DispersionOptions no_tolerance;
  no_tolerance.linear_tolerance = 0.0;
  EXPECT_THROW(shear_wave_speed(modes, no_tolerance), std::invalid_argument);
  for (auto& mode : modes) mode.oscillation.reset();
  EXPECT_THROW(shear_wave_speed(modes), std::invalid_argument);
}

TEST(ShearWaveSpeed, TransitTimeIsTwoHeightsOverSpeed) {
  // The paper: t_s ~ 470 for L_y = 72.7, i.e. u_s ~ 0.309.
  EXPECT_NEAR(shear_wave_transit_time(72.7, 2.0 * 72.7 / 470.0), 470.0, 1e-9);
  EXPECT_THROW(shear_wave_transit_time(72.7, 0.0), std::invalid_argument);
  EXPECT_NEAR(shear_wave_speed_from_modulus(0.09, 1.0), 0.3, 1e-15);
  EXPECT_THROW(shear_wave_speed_from_modulus(1.0, 0.0), std::invalid_argument);
}

TEST(ShearWaveSpeed, RejectsRaggedFrames) {
  std::vector<std::vector<double>> x = {{0.0, 1.0}, {0.0}}, v = {{0.0, 1.0}, {0.0, 1.0}};
  EXPECT_THROW(transverse_current_spectra(x, v, 0.1, 10.0), std::invalid_argument);
}

}  // namespace
}  // namespace shearflow::analysis
