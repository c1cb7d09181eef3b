#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace shearflow {

// Protocol glass only: the thermostat's temperature over the interval and the structure
// at its end (core/glass_protocol.hpp says how each is computed).
struct GlassSample {
  double temperature = 0.0;  // thermostat T (per degree of freedom) of the interval
  bool measured = false;     // the interval lies past its temperature's equilibration_time
  double k_0 = 0.0;          // wave number of density_modes and the self parts
  // S(k) = <|rho_k|^2> / N over the wave vectors with |k| in bin b, [b, b + 1) *
  // kStructureBinWidth (0 where a bin has none).
  std::vector<double> structure_factor;
  // rho_k / sqrt(N) = sum_l exp(-i k . r_l) / sqrt(N) for the wave vectors (half plane)
  // with ||k| - k_0| <= kDensityShellHalfWidth, as (Re, Im) pairs.
  std::vector<double> density_modes;
  // Per live time origin of this temperature: t - t_origin, and the self part
  // F_s(k_0, t) = (1/N) sum_l J_0(k_0 |dr_l|), with dr_l cage-relative (minus the mean
  // displacement of l's neighbours at the origin) and plain.
  std::vector<double> self_lags;
  std::vector<double> self_intermediate;
  std::vector<double> self_intermediate_plain;
};

// One sample: observables time-averaged over one sample interval (profiles per bin,
// bin 0 at the bottom wall), plus the instantaneous top-wall state at its end.
struct Sample {
  std::uint64_t index = 0;  // 0-based sample number
  std::uint64_t step = 0;   // step at the end of the interval
  double time = 0.0;        // simulated time at the end of the interval

  double bin_height = 0.0;   // actual bin height, L_y / bin count
  std::vector<double> v_x;   // <v_x>(y)
  std::vector<double> v_y;   // <v_y>(y)
  std::vector<double> dvy2;  // <dv_y^2>(y) = <v_y^2> - <v_y>^2 over the interval
  // <dv_y^2>(y) about the mean at the same phase of the wall vibration (16 phase bins of
  // omega t mod 2 pi; equal to dvy2 without vibration), so that the wall's coherent
  // in-phase motion is not counted as temperature. Empty in samples of older engines.
  std::vector<double> dvy2_phase;
  std::vector<double> phi;  // packing fraction per bin (disk area inside the bin)

  double shear_stress = 0.0;               // Eq. (4), total
  double shear_stress_kinetic = 0.0;       // Eq. (4), velocity-fluctuation part
  double shear_stress_conservative = 0.0;  // Eq. (4), spring part of the pair forces
  double shear_stress_damping = 0.0;       // Eq. (4), damping part of the pair forces
  double wall_stress_top = 0.0;            // F_x on the top wall from the bulk / L_x
  double wall_stress_bottom = 0.0;         // F_x on the bottom wall from the bulk / L_x
  double top_wall_displacement = 0.0;      // x displacement of the top wall since t = 0
  double strain = 0.0;                     // top_wall_displacement / L_y
  double kinetic_energy = 0.0;             // bulk particles, per particle
  double potential_energy = 0.0;           // all computed pairs, per bulk particle
  double contact_number = 0.0;             // mean overlapping neighbours of a bulk particle

  // Protocol shear_wave only (empty / 0 otherwise): j_perp(k_n, t) = sum_l v_l,y
  // exp(-i k_n x_l) at the end of the interval for k_n = 2 pi n / L_x, n = 1..3, as
  // (Re j_1, Im j_1, Re j_2, ...); and the static shear modulus G of the packing.
  std::vector<double> transverse_current;
  double shear_modulus = 0.0;

  std::optional<GlassSample> glass;  // protocol glass only
  // Geometry couette only (empty / 0 otherwise; the planar profiles above are then empty
  // and phi is per radial bin). Profiles per radial bin of width bin_height, bin 0 at
  // the inner ring; theta counter-clockwise positive.
  std::vector<double> v_theta;    // <v_theta>(r)
  std::vector<double> v_r;        // <v_r>(r)
  std::vector<double> dv_theta2;  // <dv_theta^2>(r) = <v_theta^2> - <v_theta>^2 over the interval
  double torque_inner = 0.0;      // z torque on the inner ring from the bulk, interval mean
  double torque_outer = 0.0;      // z torque on the outer ring from the bulk, interval mean
  double rotations = 0.0;         // Omega t / 2 pi at the end of the interval
  // Tracer positions relative to the centre at the end of the interval: x0, y0, x1, y1, ...
  std::vector<double> tracers;
};

// The middle of the averaging window of a sample stamped at its end (Sample::time), the
// time the served time averages are attributed to (docs/API.md); the stored samples
// and checkpoints keep the end stamp.
inline double averaging_midpoint(double end_time, double sample_interval) {
  return end_time - 0.5 * sample_interval;
}

}  // namespace shearflow
