#pragma once

#include <cstdint>
#include <vector>

#include "packing.hpp"
#include "particle_system.hpp"
#include "rng.hpp"
#include "spec.hpp"

namespace shearflow {

// The prepared Couette cell: particles ordered bulk, inner ring, outer ring, positions
// relative to the centre; and the tracers followed in the samples.
struct CouettePacking {
  ParticleSystem system;
  MinimizationResult quench;
  double packing_fraction = 0.0;  // disk area / area of the prepared annulus (rings included)
  std::vector<std::int32_t> tracers;
};

// The prepared annulus: inner edge R_1 - kWallThickness (0 when R_1 is that thin), outer
// edge R_2 + kWallThickness; the rings are its parts r < R_1 and r > R_2.
double couette_inner_edge(const ExperimentSpec& spec);
double couette_outer_edge(const ExperimentSpec& spec);

// The planar cell's preparation in an annulus: N/2 small and N/2 large disks, N from phi
// and the annulus' area (rings included, as the planar slabs are), at uniformly random
// positions in the annulus; relaxed with FIRE to max |F| < kPreparationForceTolerance
// between two smooth confining circles at its edges (harmonic, V = (overlap / d)^2 / 2;
// they only hold the rings' far sides and take no part in the run); then the particles
// with centres at r < R_1 become the rigid inner ring and those at r > R_2 the outer one.
CouettePacking prepare_couette_packing(const ExperimentSpec& spec, Rng& rng);

// Tracers, as in the paper's Fig. 13: of the bulk particles that the ray theta = 0 (the
// +x axis) passes through, the two nearest the outer ring, then the two nearest the
// inner ring. Particle indices.
std::vector<std::int32_t> choose_tracers(const ParticleSystem& system);

}  // namespace shearflow
