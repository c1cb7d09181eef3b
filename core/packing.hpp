#pragma once

#include <cstdint>

#include "particle_system.hpp"
#include "rng.hpp"
#include "spec.hpp"

namespace shearflow {

// Result of relaxing a configuration to the nearest energy minimum.
struct MinimizationResult {
  int iterations = 0;
  double max_force = 0.0;  // largest |F_i| at the end
  double energy = 0.0;     // potential energy at the end
  bool converged = false;
};

// FIRE (Bitzek et al., PRL 97, 170201 (2006)) on the undamped potential, periodic in
// the directions the system says, until max |F_i| < force_tolerance. Only particles
// [0, movable) move (the bulk; walls stay put); all of them by default.
MinimizationResult minimize_fire(ParticleSystem& system, double force_tolerance, int max_iterations,
                                 std::size_t movable = SIZE_MAX);

// Force tolerance of the preparation quench: max |F_i| < 1e-12 (spring forces are
// about 1e-2 at phi = 0.90, so ten orders of magnitude below a typical contact).
inline constexpr double kPreparationForceTolerance = 1e-12;

// The prepared packing of the paper's Methods and what the quench reached.
struct PreparedPacking {
  ParticleSystem system;  // ordered bulk, bottom wall, top wall; y no longer periodic
  MinimizationResult quench;
  double packing_fraction = 0.0;  // disk area / box area of the doubly periodic box
};

// N/2 small and N/2 large disks at uniformly random positions in a doubly periodic
// box L_x by (L_y + 2 w), w = kWallThickness, N from phi; quenched with FIRE; then
// the particles below y = 0 and above y = L_y become the rigid bottom and top walls.
PreparedPacking prepare_packing(const ExperimentSpec& spec, Rng& rng);

// The first half of prepare_packing: the quenched doubly periodic packing, all bulk.
PreparedPacking quench_periodic_packing(const ExperimentSpec& spec, Rng& rng);
// The second half: particles below y = 0 and above y = L_y become the walls; y stops
// being periodic; particles are reordered bulk, bottom wall, top wall.
void cut_walls(ParticleSystem& system, double L_y);

// Static shear modulus G of a walled packing: the top wall displaced by +-strain L_y
// in x, the bulk relaxed with FIRE, G = (sigma(+) - sigma(-)) / (2 strain), with
// sigma = -F_x(top wall) / L_x.
double static_shear_modulus(const ParticleSystem& walled, double L_y, double strain = 1e-4);

// Reorders the particles by role (stable): bulk, bottom wall, top wall, inner ring,
// outer ring.
void order_by_role(ParticleSystem& system);

// Disks in a doubly periodic box of height `height` for phi (even, N/2 of each size).
std::size_t particle_count(double phi, double box_x, double height);

}  // namespace shearflow
