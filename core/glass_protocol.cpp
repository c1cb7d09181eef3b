#include "glass_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

namespace shearflow {
namespace {

std::uint64_t steps_of(double time, double dt) {
  return static_cast<std::uint64_t>(std::llround(time / dt));
}

double minimum_image(double d, double period) {
  return d - period * std::round(d / period);
}

}  // namespace

GlassSchedule::GlassSchedule(const ExperimentSpec& spec)
    : temperatures_(spec.temperatures),
      steps_per_temperature_(
          std::max<std::uint64_t>(1, steps_of(spec.temperature_interval, spec.dt))),
      equilibration_steps_(steps_of(spec.equilibration_time, spec.dt)) {
  const std::uint64_t per_sample = spec.steps_per_sample();
  const std::uint64_t window_samples =
      (steps_per_temperature_ - std::min(equilibration_steps_, steps_per_temperature_)) /
      per_sample;
  origin_spacing_ = std::max<std::uint64_t>(1, window_samples / kSelfOrigins) * per_sample;
  if (temperatures_.empty()) temperatures_.push_back(0.0);
}

ScheduleStep GlassSchedule::at(std::uint64_t step) const {
  const std::uint64_t last = temperatures_.size() - 1;
  const std::uint64_t index = std::min(step / steps_per_temperature_, last);
  return {static_cast<std::size_t>(index), step - index * steps_per_temperature_};
}

double GlassSchedule::temperature(std::uint64_t step) const {
  return temperatures_[at(step).temperature_index];
}

bool GlassSchedule::is_origin(const ScheduleStep& where) const {
  if (where.offset < equilibration_steps_) return false;
  const std::uint64_t since = where.offset - equilibration_steps_;
  return since % origin_spacing_ == 0 && since / origin_spacing_ < kSelfOrigins;
}

void langevin_kick(ParticleSystem& system, double temperature, double dt, Rng& rng) {
  const double c = std::exp(-kGlassLangevinFriction * dt);
  // Uniform on [-sqrt 3, sqrt 3) has unit variance: sqrt(12) (u - 1/2).
  const double noise = std::sqrt((1.0 - c * c) * temperature) * std::sqrt(12.0);
  for (std::size_t i = 0; i < system.size(); ++i) {
    system.vx[i] = c * system.vx[i] + noise * (rng.uniform() - 0.5);
    system.vy[i] = c * system.vy[i] + noise * (rng.uniform() - 0.5);
  }
}

void set_velocities(ParticleSystem& system, double temperature, Rng& rng) {
  const std::size_t n = system.size();
  double mean_vx = 0.0, mean_vy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    system.vx[i] = rng.uniform() - 0.5;
    system.vy[i] = rng.uniform() - 0.5;
    mean_vx += system.vx[i] / n;
    mean_vy += system.vy[i] / n;
  }
  double kinetic = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    system.vx[i] -= mean_vx;
    system.vy[i] -= mean_vy;
    kinetic += 0.5 * (system.vx[i] * system.vx[i] + system.vy[i] * system.vy[i]);
  }
  // Kinetic energy per particle = T (two degrees of freedom, T/2 each).
  const double scale = std::sqrt(temperature * n / kinetic);
  for (std::size_t i = 0; i < n; ++i) {
    system.vx[i] *= scale;
    system.vy[i] *= scale;
  }
}

WaveVectors half_plane_wave_vectors(double box_x, double box_y, double max_k) {
  WaveVectors vectors;
  const double ax = 2.0 * M_PI / box_x, ay = 2.0 * M_PI / box_y;
  const int n_max = static_cast<int>(std::floor(max_k / ax));
  const int m_max = static_cast<int>(std::floor(max_k / ay));
  for (int n = 0; n <= n_max; ++n) {
    for (int m = -m_max; m <= m_max; ++m) {
      if (n == 0 && m <= 0) continue;
      const double k = std::hypot(n * ax, m * ay);
      if (k >= max_k) continue;
      vectors.n.push_back(n);
      vectors.m.push_back(m);
      vectors.magnitude.push_back(k);
    }
  }
  return vectors;
}

std::vector<double> density_modes(const ParticleSystem& system, const WaveVectors& vectors) {
  using Complex = std::complex<double>;
  const std::size_t count = vectors.n.size();
  std::vector<double> re(count, 0.0), im(count, 0.0);  // rho_v
  if (count == 0) return {};
  const int n_max = *std::max_element(vectors.n.begin(), vectors.n.end());
  int m_max = 0;
  for (int m : vectors.m) m_max = std::max(m_max, std::abs(m));
  const double ax = 2.0 * M_PI / system.box_x, ay = 2.0 * M_PI / system.box_y;
  std::vector<Complex> ex(n_max + 1), ey(2 * m_max + 1);
  for (std::size_t l = 0; l < system.size(); ++l) {
    // exp(-i n a x) by powers of exp(-i a x); exact phases every 8 powers keep the
    // rounding small.
    const Complex step_x = std::polar(1.0, -ax * system.x[l]);
    const Complex step_y = std::polar(1.0, -ay * system.y[l]);
    ex[0] = 1.0;
    for (int n = 1; n <= n_max; ++n) {
      ex[n] = n % 8 == 0 ? std::polar(1.0, -ax * n * system.x[l]) : ex[n - 1] * step_x;
    }
    ey[m_max] = 1.0;
    for (int m = 1; m <= m_max; ++m) {
      ey[m_max + m] =
          m % 8 == 0 ? std::polar(1.0, -ay * m * system.y[l]) : ey[m_max + m - 1] * step_y;
      ey[m_max - m] = std::conj(ey[m_max + m]);
    }
    // rho_v += ex_n ey_m, the product written out (std::complex's operator* checks its
    // result for NaN, a branch in the innermost loop; finite factors give the same bits).
    for (std::size_t v = 0; v < count; ++v) {
      const Complex a = ex[vectors.n[v]], b = ey[m_max + vectors.m[v]];
      re[v] += a.real() * b.real() - a.imag() * b.imag();
      im[v] += a.real() * b.imag() + a.imag() * b.real();
    }
  }
  std::vector<double> pairs(2 * count);
  for (std::size_t v = 0; v < count; ++v) {
    pairs[2 * v] = re[v];
    pairs[2 * v + 1] = im[v];
  }
  return pairs;
}

GlassObserver::GlassObserver(const ExperimentSpec& spec, const ParticleSystem& system,
                             const GlassState& state)
    : schedule_(spec),
      dt_(spec.dt),
      all_(half_plane_wave_vectors(system.box_x, system.box_y, kStructureMaxK)) {
  for (std::size_t o = 0; o < state.origin_steps.size(); ++o) {
    std::vector<std::int32_t> members = cage_of(system, state.origin_x[o], state.origin_y[o]);
    const std::size_t n = system.size();
    cage_start_.emplace_back(members.begin(), members.begin() + static_cast<long>(n + 1));
    cage_members_.emplace_back(members.begin() + static_cast<long>(n + 1), members.end());
  }
}

// The cages of the configuration (x, y): CSR start offsets (n + 1 of them) followed by
// the members, in one array.
std::vector<std::int32_t> GlassObserver::cage_of(const ParticleSystem& system,
                                                 const std::vector<double>& x,
                                                 const std::vector<double>& y) const {
  const std::size_t n = system.size();
  std::vector<std::vector<std::int32_t>> cages(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double dx = minimum_image(x[j] - x[i], system.box_x);
      const double dy = minimum_image(y[j] - y[i], system.box_y);
      const double reach = kCageRange * 0.5 * (system.diameter[i] + system.diameter[j]);
      if (dx * dx + dy * dy < reach * reach) {
        cages[i].push_back(static_cast<std::int32_t>(j));
        cages[j].push_back(static_cast<std::int32_t>(i));
      }
    }
  }
  std::vector<std::int32_t> csr(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    csr[i + 1] = csr[i] + static_cast<std::int32_t>(cages[i].size());
  }
  for (const auto& cage : cages) csr.insert(csr.end(), cage.begin(), cage.end());
  return csr;
}

void GlassObserver::add_origin(GlassState& state, const ParticleSystem& system,
                               std::uint64_t step) {
  state.origin_steps.push_back(step);
  state.origin_x.push_back(state.unwrapped_x);
  state.origin_y.push_back(state.unwrapped_y);
  std::vector<std::int32_t> members = cage_of(system, state.unwrapped_x, state.unwrapped_y);
  const std::size_t n = system.size();
  cage_start_.emplace_back(members.begin(), members.begin() + static_cast<long>(n + 1));
  cage_members_.emplace_back(members.begin() + static_cast<long>(n + 1), members.end());
}

GlassState GlassObserver::initial_state(const ParticleSystem& system) {
  GlassState state;
  const std::vector<double> rho = density_modes(system, all_);
  const double n = static_cast<double>(system.size());
  double best = -1.0;
  const auto steps = std::lround((kPeakWindowHigh - kPeakWindowLow) / kStructureBinWidth);
  for (long i = 0; i <= steps; ++i) {
    const double k = kPeakWindowLow + static_cast<double>(i) * kStructureBinWidth;
    double sum = 0.0;
    int count = 0;
    for (std::size_t v = 0; v < all_.magnitude.size(); ++v) {
      if (std::fabs(all_.magnitude[v] - k) > kPeakSmoothing) continue;
      sum += (rho[2 * v] * rho[2 * v] + rho[2 * v + 1] * rho[2 * v + 1]) / n;
      ++count;
    }
    if (count > 0 && sum / count > best) {
      best = sum / count;
      state.k_0 = k;
    }
  }
  state.unwrapped_x = state.last_x = system.x;
  state.unwrapped_y = state.last_y = system.y;
  cage_start_.clear();
  cage_members_.clear();
  if (schedule_.is_origin(schedule_.at(0))) add_origin(state, system, 0);
  return state;
}

GlassSample GlassObserver::observe(GlassState& state, const ParticleSystem& system,
                                   std::uint64_t step, std::uint64_t steps_per_sample) {
  const std::size_t n = system.size();
  for (std::size_t l = 0; l < n; ++l) {
    state.unwrapped_x[l] += minimum_image(system.x[l] - state.last_x[l], system.box_x);
    state.unwrapped_y[l] += minimum_image(system.y[l] - state.last_y[l], system.box_y);
  }
  state.last_x = system.x;
  state.last_y = system.y;

  GlassSample sample;
  const ScheduleStep begin = schedule_.at(step - steps_per_sample);
  sample.temperature = schedule_.temperature(step - steps_per_sample);
  sample.measured = begin.offset >= schedule_.equilibration_steps();
  sample.k_0 = state.k_0;

  // S(k) in bins, and the modes of the k_0 shell.
  const std::vector<double> rho = density_modes(system, all_);
  const auto bins = static_cast<std::size_t>(std::lround(kStructureMaxK / kStructureBinWidth));
  std::vector<double> sum(bins, 0.0), count(bins, 0.0);
  const double inverse_n = 1.0 / static_cast<double>(n);
  const double root_n = std::sqrt(static_cast<double>(n));
  for (std::size_t v = 0; v < all_.magnitude.size(); ++v) {
    const auto bin = std::min(
        bins - 1, static_cast<std::size_t>(std::floor(all_.magnitude[v] / kStructureBinWidth)));
    sum[bin] += (rho[2 * v] * rho[2 * v] + rho[2 * v + 1] * rho[2 * v + 1]) * inverse_n;
    count[bin] += 1.0;
    if (std::fabs(all_.magnitude[v] - state.k_0) <= kDensityShellHalfWidth) {
      sample.density_modes.push_back(rho[2 * v] / root_n);
      sample.density_modes.push_back(rho[2 * v + 1] / root_n);
    }
  }
  sample.structure_factor.resize(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    sample.structure_factor[b] = count[b] > 0.0 ? sum[b] / count[b] : 0.0;
  }

  // Self parts relative to each live origin.
  for (std::size_t o = 0; o < state.origin_steps.size(); ++o) {
    const auto& x0 = state.origin_x[o];
    const auto& y0 = state.origin_y[o];
    const auto& start = cage_start_[o];
    const auto& members = cage_members_[o];
    double cage_relative = 0.0, plain = 0.0;
    for (std::size_t l = 0; l < n; ++l) {
      const double dx = state.unwrapped_x[l] - x0[l];
      const double dy = state.unwrapped_y[l] - y0[l];
      double mean_dx = 0.0, mean_dy = 0.0;
      const std::int32_t size = start[l + 1] - start[l];
      for (std::int32_t c = start[l]; c < start[l + 1]; ++c) {
        const auto j = static_cast<std::size_t>(members[static_cast<std::size_t>(c)]);
        mean_dx += state.unwrapped_x[j] - x0[j];
        mean_dy += state.unwrapped_y[j] - y0[j];
      }
      if (size > 0) {
        mean_dx /= size;
        mean_dy /= size;
      }
      plain += std::cyl_bessel_j(0.0, state.k_0 * std::hypot(dx, dy));
      cage_relative += std::cyl_bessel_j(0.0, state.k_0 * std::hypot(dx - mean_dx, dy - mean_dy));
    }
    sample.self_lags.push_back(static_cast<double>(step - state.origin_steps[o]) * dt_);
    sample.self_intermediate.push_back(cage_relative * inverse_n);
    sample.self_intermediate_plain.push_back(plain * inverse_n);
  }

  // Origins for the intervals that follow: dropped when a new temperature begins.
  const ScheduleStep next = schedule_.at(step);
  if (next.temperature_index != begin.temperature_index) {
    state.origin_steps.clear();
    state.origin_x.clear();
    state.origin_y.clear();
    cage_start_.clear();
    cage_members_.clear();
  }
  if (schedule_.is_origin(next)) add_origin(state, system, step);
  return sample;
}

}  // namespace shearflow
