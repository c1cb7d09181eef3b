#pragma once

#include <ostream>

#include "particle_system.hpp"
#include "spec.hpp"

namespace shearflow {

// LAMMPS data file, atom_style sphere: types 1 small bulk, 2 large bulk, 3 small
// bottom wall, 4 large bottom wall, 5 small top wall, 6 large top wall; mass 1
// (density 1 / (4/3 pi r^3): read_data takes a volume density even in 2D, and the
// bench input also sets mass 1). Box y spans the wall slabs. A Couette cell (rings):
// types 3/4 inner ring, 5/6 outer ring, positions about the centre in a square box.
void write_lammps_data(std::ostream& out, const ParticleSystem& system);

// Extended XYZ (OVITO): species S/L for bulk, BW/TW for wall particles, with
// radius and velocity columns and the periodic lattice in the comment line; a Couette
// cell's rings are IR/OR, nothing periodic.
void write_extended_xyz(std::ostream& out, const ParticleSystem& system, double time);

}  // namespace shearflow
