#pragma once

#include <cmath>

namespace shearflow {

// The paper's contact law for one overlapping pair, Eqs. (1)-(2):
//   V = (1/2) (1 - r/s)^2,  F_spring = -dV/dr = (1 - r/s) / s  (stiffness 1/s^2),
//   F_damp = -b_n [(v_i - v_j) . n] n.
// Units: epsilon = 1, m = 1, small diameter = 1.
struct HarmonicDampedContact {
  double b_n = 0.0;

  // Spring force magnitude along n (repulsive positive) at separation r < s.
  static double spring_force(double r, double s) { return (1.0 - r / s) / s; }
  static double energy(double r, double s) {
    const double overlap = 1.0 - r / s;
    return 0.5 * overlap * overlap;
  }
  // Damping force along n for normal relative velocity v_n = (v_i - v_j) . n.
  double damping_force(double normal_velocity) const { return -b_n * normal_velocity; }
};

}  // namespace shearflow
