#include "analysis/shear_wave.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <complex>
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
