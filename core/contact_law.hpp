#pragma once

#include <cmath>

namespace shearflow {

// The paper's contact law for one overlapping pair, Eqs. (1)-(2):
//   V = (1/2) (1 - r/s)^2,  F_spring = -dV/dr = (1 - r/s) / s  (stiffness 1/s^2),
//   F_damp = -b_n [(v_i - v_j) . n] n.
// Units: epsilon = 1, m = 1, small diameter = 1.
struct HarmonicDampedContact {
  double b_n = 0.0;

  // Stiffness of the pair: eps / s^2.
  static double stiffness(double s) { return 1.0 / (s * s); }
  // Spring force magnitude along n (repulsive positive) at separation r < s:
  // (1 - r/s)/s = (s - r) * stiffness.
  static double spring_force(double r, double s, double stiffness) { return (s - r) * stiffness; }
  static double energy(double r, double s) {
    const double overlap = 1.0 - r / s;
    return 0.5 * overlap * overlap;
  }
  // Damping force along n for normal relative velocity v_n = (v_i - v_j) . n.
  double damping_force(double normal_velocity) const { return -b_n * normal_velocity; }
};

}  // namespace shearflow
