#include "export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

namespace shearflow {
namespace {

constexpr int kLammpsTypeCount = 6;

bool is_large(double diameter) {
  return diameter > 0.5 * (kSmallDiameter + kLargeDiameter);
}

// LAMMPS atom type: 1/2 small/large bulk, 3/4 bottom wall (inner ring), 5/6 top wall
// (outer ring).
int lammps_type(ParticleRole role, double diameter) {
  const int size_offset = is_large(diameter) ? 2 : 1;
  switch (role) {
    case ParticleRole::Bulk:
      return size_offset;
    case ParticleRole::BottomWall:
    case ParticleRole::InnerRing:
      return 2 + size_offset;
    case ParticleRole::TopWall:
    case ParticleRole::OuterRing:
      return 4 + size_offset;
  }
  return size_offset;
}

// A Couette cell's system: its rings, centred on the origin, nothing periodic.
bool is_couette(const ParticleSystem& system) {
  return system.count(ParticleRole::InnerRing) + system.count(ParticleRole::OuterRing) > 0;
}

// The square [-h, h]^2 that holds every disk of a Couette cell.
double couette_half_width(const ParticleSystem& system) {
  double half = 0.5 * system.box_x;
  for (std::size_t i = 0; i < system.size(); ++i) {
    const double radius = 0.5 * system.diameter[i];
    half = std::max({half, std::abs(system.x[i]) + radius, std::abs(system.y[i]) + radius});
  }
  return half;
}

const char* xyz_species(ParticleRole role, double diameter) {
  switch (role) {
    case ParticleRole::Bulk:
      return is_large(diameter) ? "L" : "S";
    case ParticleRole::BottomWall:
      return "BW";
    case ParticleRole::TopWall:
      return "TW";
    case ParticleRole::InnerRing:
      return "IR";
    case ParticleRole::OuterRing:
      return "OR";
  }
  return "S";
}

// x folded into [0, L_x); guards the rounding case where x + L_x == L_x.
double wrap_x(double x, double box_x) {
  double wrapped = std::fmod(x, box_x);
  if (wrapped < 0.0) wrapped += box_x;
  if (wrapped >= box_x) wrapped = 0.0;
  return wrapped;
}

// The y extent written for a cut system: the preparation box, widened if a (vibrated)
// wall particle has left it, so that a LAMMPS 'f' boundary loses no atom.
struct YExtent {
  double low, high;
};

YExtent y_extent(const ParticleSystem& system) {
  YExtent extent{system.y_low, system.y_low + system.box_y};
  if (system.periodic_y) return extent;
  for (std::size_t i = 0; i < system.size(); ++i) {
    const double radius = 0.5 * system.diameter[i];
    extent.low = std::min(extent.low, system.y[i] - radius);
    extent.high = std::max(extent.high, system.y[i] + radius);
  }
  return extent;
}

// printf-style formatting of one line (std::format is not in GCC 12).
__attribute__((format(printf, 2, 3))) void print(std::ostream& out, const char* format, ...) {
  char line[512];
  std::va_list values;
  va_start(values, format);
  const int length = std::vsnprintf(line, sizeof line, format, values);
  va_end(values);
  if (length < 0 || length >= static_cast<int>(sizeof line)) {
    throw std::logic_error("export: formatted line too long");
  }
  out.write(line, length);
}

// The Couette cell as a LAMMPS data file: positions relative to the centre in a square
// box holding every disk (LAMMPS 'f f p' boundaries), types as lammps_type; the angular
// velocity about z last (0 without dynamic friction, Omega on the inner ring with it).
void write_couette_lammps_data(std::ostream& out, const ParticleSystem& system) {
  const double half = couette_half_width(system);
  print(out,
        "LAMMPS data file from shearflow: Couette cell, %zu bulk, %zu inner ring, %zu outer "
        "ring disks (types 1/2 bulk, 3/4 inner ring, 5/6 outer ring)\n\n",
        system.count(ParticleRole::Bulk), system.count(ParticleRole::InnerRing),
        system.count(ParticleRole::OuterRing));
  print(out, "%zu atoms\n%d atom types\n\n", system.size(), kLammpsTypeCount);
  print(out, "%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n-0.5 0.5 zlo zhi\n\n", -half, half, -half,
        half);
  out << "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < system.size(); ++i) {
    const double radius = 0.5 * system.diameter[i];
    const double density = 1.0 / (4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
    print(out, "%zu %d %.17g %.17g %.17g %.17g 0\n", i + 1,
          lammps_type(system.role[i], system.diameter[i]), system.diameter[i], density, system.x[i],
          system.y[i]);
  }
  out << "\nVelocities\n\n";
  for (std::size_t i = 0; i < system.size(); ++i) {
    print(out, "%zu %.17g %.17g 0 0 0 %.17g\n", i + 1, system.vx[i], system.vy[i], system.omega[i]);
  }
}

// The Couette cell as an extended XYZ frame: species S/L bulk, IR/OR rings, nothing
// periodic, the lattice the square that holds every disk.
void write_couette_extended_xyz(std::ostream& out, const ParticleSystem& system, double time) {
  const double half = couette_half_width(system);
  print(out, "%zu\n", system.size());
  print(out,
        "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 1\" Origin=\"%.17g %.17g -0.5\" pbc=\"F F F\" "
        "Time=%.17g Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3\n",
        2.0 * half, 2.0 * half, -half, -half, time);
  for (std::size_t i = 0; i < system.size(); ++i) {
    print(out, "%s %.17g %.17g 0 %.17g %.17g %.17g 0\n",
          xyz_species(system.role[i], system.diameter[i]), system.x[i], system.y[i],
          0.5 * system.diameter[i], system.vx[i], system.vy[i]);
  }
}

}  // namespace

// LAMMPS data file for atom_style sphere (columns: id type diameter density x y z;
// velocities: id vx vy vz wx wy wz, the angular velocity about z last).
// read_data sets mass = 4/3 pi r^3 density even with 'dimension 2' (checked with
// LAMMPS 29 Sep 2021, Debian 20220106: diameter 1, density 1 gives mass 0.5236; the
// same in current sources; only 'set density/disc' is areal), so the density
// written is 1 / (4/3 pi r^3), which gives mass 1 to within rounding.
void write_lammps_data(std::ostream& out, const ParticleSystem& system) {
  if (is_couette(system)) {
    write_couette_lammps_data(out, system);
    return;
  }
  const YExtent extent = y_extent(system);
  print(out, "LAMMPS data file from shearflow: %zu bulk, %zu bottom wall, %zu top wall disks\n\n",
        system.count(ParticleRole::Bulk), system.count(ParticleRole::BottomWall),
        system.count(ParticleRole::TopWall));
  print(out, "%zu atoms\n%d atom types\n\n", system.size(), kLammpsTypeCount);
  print(out, "0 %.17g xlo xhi\n%.17g %.17g ylo yhi\n-0.5 0.5 zlo zhi\n\n", system.box_x, extent.low,
        extent.high);
  out << "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < system.size(); ++i) {
    const double radius = 0.5 * system.diameter[i];
    const double density = 1.0 / (4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
    print(out, "%zu %d %.17g %.17g %.17g %.17g 0\n", i + 1,
          lammps_type(system.role[i], system.diameter[i]), system.diameter[i], density,
          wrap_x(system.x[i], system.box_x), system.y[i]);
  }
  out << "\nVelocities\n\n";
  for (std::size_t i = 0; i < system.size(); ++i) {
    print(out, "%zu %.17g %.17g 0 0 0 %.17g\n", i + 1, system.vx[i], system.vy[i], system.omega[i]);
  }
}

// Extended XYZ frame: the comment line carries the lattice, origin, periodicity
// (y periodic only before the walls are cut) and time; OVITO maps species, pos,
// radius and velo to its particle type, position, radius and velocity.
void write_extended_xyz(std::ostream& out, const ParticleSystem& system, double time) {
  if (is_couette(system)) {
    write_couette_extended_xyz(out, system, time);
    return;
  }
  const YExtent extent = y_extent(system);
  print(out, "%zu\n", system.size());
  print(out,
        "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 1\" Origin=\"0 %.17g -0.5\" pbc=\"T %s F\" "
        "Time=%.17g Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3\n",
        system.box_x, extent.high - extent.low, extent.low, system.periodic_y ? "T" : "F", time);
  for (std::size_t i = 0; i < system.size(); ++i) {
    print(out, "%s %.17g %.17g 0 %.17g %.17g %.17g 0\n",
          xyz_species(system.role[i], system.diameter[i]), wrap_x(system.x[i], system.box_x),
          system.y[i], 0.5 * system.diameter[i], system.vx[i], system.vy[i]);
  }
}

}  // namespace shearflow
