#pragma once

#include <ostream>

#include "particle_system.hpp"
#include "spec.hpp"

namespace shearflow {

// LAMMPS data file, atom_style sphere: types 1 small bulk, 2 large bulk, 3 small
// bottom wall, 4 large bottom wall, 5 small top wall, 6 large top wall; mass 1
// (density chosen so that pi r^2 rho = 1 in 2D). Box y spans the wall slabs.
void write_lammps_data(std::ostream& out, const ParticleSystem& system);

// Extended XYZ (OVITO): species S/L for bulk, BW/TW for wall particles, with
// radius and velocity columns and the periodic lattice in the comment line.
void write_extended_xyz(std::ostream& out, const ParticleSystem& system, double time);

}  // namespace shearflow
