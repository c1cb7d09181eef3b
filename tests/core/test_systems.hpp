#pragma once

#include <cmath>

#include "force_compute.hpp"
#include "integrator.hpp"
#include "neighbor_list.hpp"
#include "particle_system.hpp"
#include "rng.hpp"

namespace shearflow::testing {

// Two bulk disks in a large doubly periodic box.
inline ParticleSystem two_disks(double d1, double d2, double x1, double y1, double x2, double y2,
                                double box = 40.0) {
  ParticleSystem system;
  system.box_x = box;
  system.box_y = box;
  system.y_low = 0.0;
  system.periodic_y = true;
  system.resize(2);
  system.diameter = {d1, d2};
  system.x = {x1, x2};
  system.y = {y1, y2};
  return system;
}

// Random bulk disks (half small, half large) in a doubly periodic box at area fraction phi.
inline ParticleSystem random_disks(std::size_t n, double phi, std::uint64_t seed) {
  ParticleSystem system;
  const double area = 0.25 * M_PI * 0.5 * (1.0 + 1.96) * static_cast<double>(n) / phi;
  system.box_x = std::sqrt(area);
  system.box_y = system.box_x;
  system.y_low = 0.0;
  system.periodic_y = true;
  system.resize(n);
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    system.diameter[i] = i % 2 ? 1.4 : 1.0;
    system.x[i] = rng.uniform() * system.box_x;
    system.y[i] = rng.uniform() * system.box_y;
  }
  return system;
}

// Total energy: kinetic (unit masses) plus the pair potential.
inline double total_energy(const ParticleSystem& system, const NeighborList& list,
                           const ForceCompute& forces) {
  double kinetic = 0.0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    kinetic += 0.5 * (system.vx[i] * system.vx[i] + system.vy[i] * system.vy[i]);
  }
  return kinetic + forces.potential_energy(system, list);
}

// Advances all particles as bulk with the engine's integrator, list and force loop.
inline void run_steps(ParticleSystem& system, NeighborList& list, const ForceCompute& forces,
                      const VelocityVerlet& integrator, int steps) {
  for (int k = 0; k < steps; ++k) {
    integrator.first_half(system, system.size());
    list.update(system);
    forces.compute(system, list);
    integrator.second_half(system, system.size());
  }
}

}  // namespace shearflow::testing
