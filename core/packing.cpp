#include "packing.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "force_compute.hpp"
#include "neighbor_list.hpp"

namespace shearflow {
namespace {

double max_force(const ParticleSystem& system, std::size_t movable) {
  double largest = 0.0;
  for (std::size_t i = 0; i < movable; ++i) {
    largest = std::max(largest, system.fx[i] * system.fx[i] + system.fy[i] * system.fy[i]);
  }
  return std::sqrt(largest);
}

}  // namespace

// Reorders the particles bulk first, then bottom wall, then top wall, each group in
// rows of height kLocalityRow from the bottom and by x within a row: particles that
// touch lie close in memory (as in the neighbour list's cells), which the force loop
// and the list build read faster; rows stay rows under shear.
void order_by_role(ParticleSystem& system) {
  constexpr double kLocalityRow = 2.0;
  std::vector<std::size_t> order(system.size());
  std::iota(order.begin(), order.end(), 0);
  auto row = [&](std::size_t i) { return std::floor(system.y[i] / kLocalityRow); };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (system.role[a] != system.role[b]) return system.role[a] < system.role[b];
    if (row(a) != row(b)) return row(a) < row(b);
    return system.x[a] < system.x[b];
  });
  ParticleSystem sorted = system;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    sorted.x[k] = system.x[i];
    sorted.y[k] = system.y[i];
    sorted.vx[k] = system.vx[i];
    sorted.vy[k] = system.vy[i];
    sorted.fx[k] = system.fx[i];
    sorted.fy[k] = system.fy[i];
    sorted.diameter[k] = system.diameter[i];
    sorted.role[k] = system.role[i];
  }
  system = std::move(sorted);
}

std::size_t particle_count(double phi, double box_x, double height) {
  const double mean_disk_area =
      0.25 * M_PI * 0.5 * (kSmallDiameter * kSmallDiameter + kLargeDiameter * kLargeDiameter);
  const double pairs = std::round(0.5 * phi * box_x * height / mean_disk_area);
  return 2 * static_cast<std::size_t>(std::max(1.0, pairs));
}

MinimizationResult minimize_fire(ParticleSystem& system, double force_tolerance, int max_iterations,
                                 std::size_t movable) {
  // FIRE parameters as recommended by Bitzek et al.
  constexpr double kDtStart = 0.05, kDtMax = 0.5, kIncrease = 1.1, kDecrease = 0.5;
  constexpr double kAlphaStart = 0.1, kAlphaShrink = 0.99;
  constexpr int kDelay = 5;
  const ForceCompute forces(0.0);
  NeighborList list;
  const std::size_t n = std::min(movable, system.size());
  std::fill(system.vx.begin(), system.vx.end(), 0.0);
  std::fill(system.vy.begin(), system.vy.end(), 0.0);
  list.build(system);
  forces.compute(system, list);

  MinimizationResult result;
  double dt = kDtStart, alpha = kAlphaStart;
  int since_negative = 0;
  for (result.iterations = 0; result.iterations < max_iterations; ++result.iterations) {
    result.max_force = max_force(system, n);
    if (result.max_force < force_tolerance) {
      result.converged = true;
      break;
    }
    double power = 0.0, v_norm = 0.0, f_norm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      power += system.fx[i] * system.vx[i] + system.fy[i] * system.vy[i];
      v_norm += system.vx[i] * system.vx[i] + system.vy[i] * system.vy[i];
      f_norm += system.fx[i] * system.fx[i] + system.fy[i] * system.fy[i];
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
    // Semi-implicit Euler step of unit-mass particles.
    for (std::size_t i = 0; i < n; ++i) {
      system.vx[i] += dt * system.fx[i];
      system.vy[i] += dt * system.fy[i];
      system.x[i] += dt * system.vx[i];
      system.y[i] += dt * system.vy[i];
    }
    list.update(system);
    forces.compute(system, list);
  }
  result.energy = forces.potential_energy(system, list);
  std::fill(system.vx.begin(), system.vx.end(), 0.0);
  std::fill(system.vy.begin(), system.vy.end(), 0.0);
  return result;
}

PreparedPacking quench_periodic_packing(const ExperimentSpec& spec, Rng& rng) {
  PreparedPacking packing;
  ParticleSystem& system = packing.system;
  const double height = spec.L_y + 2.0 * kWallThickness;
  system.box_x = spec.L_x();
  system.box_y = height;
  system.y_low = -kWallThickness;
  system.periodic_y = true;
  const std::size_t n = particle_count(spec.phi, system.box_x, height);
  system.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    system.diameter[i] = i % 2 == 0 ? kSmallDiameter : kLargeDiameter;
    system.x[i] = rng.uniform() * system.box_x;
    system.y[i] = system.y_low + rng.uniform() * height;
  }
  double disk_area = 0.0;
  for (double d : system.diameter) disk_area += 0.25 * M_PI * d * d;
  packing.packing_fraction = disk_area / (system.box_x * height);

  packing.quench = minimize_fire(system, kPreparationForceTolerance, 2'000'000);
  if (!packing.quench.converged) {
    throw std::runtime_error("preparation: FIRE did not reach max |F| < 1e-12 (reached " +
                             std::to_string(packing.quench.max_force) + ")");
  }
  std::fill(system.fx.begin(), system.fx.end(), 0.0);
  std::fill(system.fy.begin(), system.fy.end(), 0.0);
  return packing;
}

void cut_walls(ParticleSystem& system, double L_y) {
  for (std::size_t i = 0; i < system.size(); ++i) {
    if (system.y[i] < 0.0)
      system.role[i] = ParticleRole::BottomWall;
    else if (system.y[i] > L_y)
      system.role[i] = ParticleRole::TopWall;
  }
  system.periodic_y = false;
  order_by_role(system);
}

PreparedPacking prepare_packing(const ExperimentSpec& spec, Rng& rng) {
  PreparedPacking packing = quench_periodic_packing(spec, rng);
  cut_walls(packing.system, spec.L_y);
  return packing;
}

double static_shear_modulus(const ParticleSystem& walled, double L_y, double strain) {
  const std::size_t bulk = walled.count(ParticleRole::Bulk);
  const ForceCompute forces(0.0);
  auto stress_at = [&](double applied) {
    ParticleSystem system = walled;
    for (std::size_t i = 0; i < system.size(); ++i) {
      if (system.role[i] == ParticleRole::TopWall) system.x[i] += applied * L_y;
    }
    const auto relaxed = minimize_fire(system, kPreparationForceTolerance, 2'000'000, bulk);
    if (!relaxed.converged) {
      throw std::runtime_error("shear modulus: FIRE did not converge (max |F| " +
                               std::to_string(relaxed.max_force) + ")");
    }
    double top_force = 0.0;
    for (std::size_t i = bulk; i < system.size(); ++i) {
      if (system.role[i] == ParticleRole::TopWall) top_force += system.fx[i];
    }
    return -top_force / system.box_x;
  };
  return (stress_at(strain) - stress_at(-strain)) / (2.0 * strain);
}

}  // namespace shearflow
