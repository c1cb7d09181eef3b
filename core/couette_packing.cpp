#include "couette_packing.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "couette_forces.hpp"
#include "couette_neighbor_list.hpp"

namespace shearflow {
namespace {

// Harmonic confinement between the circles r = inner and r = outer (inner 0: none):
// adds its forces and returns its energy.
double add_confinement(ParticleSystem& system, double inner, double outer) {
  double energy = 0.0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    const double radius = 0.5 * system.diameter[i];
    const double r = std::hypot(system.x[i], system.y[i]);
    double push = 0.0;  // outward force magnitude
    if (r + radius > outer)
      push -= (r + radius - outer) / (system.diameter[i] * system.diameter[i]);
    if (inner > 0.0 && r - radius < inner) {
      push += (inner - r + radius) / (system.diameter[i] * system.diameter[i]);
    }
    if (push == 0.0 || r == 0.0) continue;
    const double d = system.diameter[i];
    energy += 0.5 * d * d * push * push;
    system.fx[i] += push * system.x[i] / r;
    system.fy[i] += push * system.y[i] / r;
  }
  return energy;
}

// FIRE (Bitzek et al., PRL 97, 170201 (2006)), with minimize_fire's parameters, on the
// undamped pair potential plus the confinement; every particle moves.
MinimizationResult relax_in_annulus(ParticleSystem& system, double inner, double outer,
                                    double force_tolerance, int max_iterations) {
  constexpr double kDtStart = 0.05, kDtMax = 0.5, kIncrease = 1.1, kDecrease = 0.5;
  constexpr double kAlphaStart = 0.1, kAlphaShrink = 0.99;
  constexpr int kDelay = 5;
  const CouetteForces forces(0.0);
  CouetteNeighborList list;
  const std::size_t n = system.size();
  std::fill(system.vx.begin(), system.vx.end(), 0.0);
  std::fill(system.vy.begin(), system.vy.end(), 0.0);
  auto compute = [&] {
    const double pair_energy = forces.compute(system, list).potential_energy;
    return pair_energy + add_confinement(system, inner, outer);
  };
  list.build(system);
  double energy = compute();
  MinimizationResult result;
  double dt = kDtStart, alpha = kAlphaStart;
  int since_negative = 0;
  for (result.iterations = 0; result.iterations < max_iterations; ++result.iterations) {
    double largest = 0.0, power = 0.0, v_norm = 0.0, f_norm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double f2 = system.fx[i] * system.fx[i] + system.fy[i] * system.fy[i];
      largest = std::max(largest, f2);
      power += system.fx[i] * system.vx[i] + system.fy[i] * system.vy[i];
      v_norm += system.vx[i] * system.vx[i] + system.vy[i] * system.vy[i];
      f_norm += f2;
    }
    result.max_force = std::sqrt(largest);
    if (result.max_force < force_tolerance) {
      result.converged = true;
      break;
    }
    if (power > 0.0) {
      const double mix = f_norm > 0.0 ? alpha * std::sqrt(v_norm / f_norm) : 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        system.vx[i] = (1.0 - alpha) * system.vx[i] + mix * system.fx[i];
        system.vy[i] = (1.0 - alpha) * system.vy[i] + mix * system.fy[i];
      }
      if (++since_negative > kDelay) {
        dt = std::min(dt * kIncrease, kDtMax);
        alpha *= kAlphaShrink;
      }
    } else {
      since_negative = 0;
      dt *= kDecrease;
      alpha = kAlphaStart;
      std::fill(system.vx.begin(), system.vx.end(), 0.0);
      std::fill(system.vy.begin(), system.vy.end(), 0.0);
    }
    for (std::size_t i = 0; i < n; ++i) {
      system.vx[i] += dt * system.fx[i];
      system.vy[i] += dt * system.fy[i];
      system.x[i] += dt * system.vx[i];
      system.y[i] += dt * system.vy[i];
    }
    list.update(system);
    energy = compute();
  }
  result.energy = energy;
  std::fill(system.vx.begin(), system.vx.end(), 0.0);
  std::fill(system.vy.begin(), system.vy.end(), 0.0);
  return result;
}

}  // namespace

double couette_inner_edge(const ExperimentSpec& spec) {
  return std::max(0.0, spec.R_1 - kWallThickness);
}

double couette_outer_edge(const ExperimentSpec& spec) {
  return spec.R_2 + kWallThickness;
}

CouettePacking prepare_couette_packing(const ExperimentSpec& spec, Rng& rng) {
  CouettePacking packing;
  ParticleSystem& system = packing.system;
  const double inner = couette_inner_edge(spec);
  const double outer = couette_outer_edge(spec);
  const double annulus = M_PI * (outer * outer - inner * inner);
  system.box_x = 2.0 * outer;  // the bounding square of the cell, centred on 0
  system.box_y = 2.0 * outer;
  system.y_low = -outer;
  system.periodic_y = false;
  const std::size_t n = particle_count(spec.phi, annulus, 1.0);
  system.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    system.diameter[i] = i % 2 == 0 ? kSmallDiameter : kLargeDiameter;
    // Uniform in area: r^2 uniform between the edges' squares.
    const double r = std::sqrt(inner * inner + rng.uniform() * (outer * outer - inner * inner));
    const double theta = 2.0 * M_PI * rng.uniform();
    system.x[i] = r * std::cos(theta);
    system.y[i] = r * std::sin(theta);
  }
  double disk_area = 0.0;
  for (double d : system.diameter) disk_area += 0.25 * M_PI * d * d;
  packing.packing_fraction = disk_area / annulus;

  packing.quench = relax_in_annulus(system, inner, outer, kPreparationForceTolerance, 2'000'000);
  if (!packing.quench.converged) {
    throw std::runtime_error(
        "preparation: FIRE did not reach max |F| < 1e-12 in the annulus "
        "(reached " +
        std::to_string(packing.quench.max_force) + ")");
  }
  std::fill(system.fx.begin(), system.fx.end(), 0.0);
  std::fill(system.fy.begin(), system.fy.end(), 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::hypot(system.x[i], system.y[i]);
    if (r < spec.R_1)
      system.role[i] = ParticleRole::InnerRing;
    else if (r > spec.R_2)
      system.role[i] = ParticleRole::OuterRing;
  }
  order_by_role(system);
  packing.tracers = choose_tracers(system);
  return packing;
}

std::vector<std::int32_t> choose_tracers(const ParticleSystem& system) {
  std::vector<std::int32_t> on_ray;
  for (std::size_t i = 0; i < system.size(); ++i) {
    if (system.role[i] == ParticleRole::Bulk && system.x[i] > 0.0 &&
        std::abs(system.y[i]) < 0.5 * system.diameter[i]) {
      on_ray.push_back(static_cast<std::int32_t>(i));
    }
  }
  auto radius = [&](std::int32_t i) { return std::hypot(system.x[i], system.y[i]); };
  std::sort(on_ray.begin(), on_ray.end(),
            [&](std::int32_t a, std::int32_t b) { return radius(a) > radius(b); });
  std::vector<std::int32_t> tracers;
  for (std::size_t k = 0; k < std::min<std::size_t>(2, on_ray.size()); ++k) {
    tracers.push_back(on_ray[k]);
  }
  for (std::size_t k = 0; k < 2 && on_ray.size() >= 2 + k + 1; ++k) {
    tracers.push_back(on_ray[on_ray.size() - 1 - k]);
  }
  return tracers;
}

}  // namespace shearflow
