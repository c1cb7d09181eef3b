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

// The geometry of one overlapping pair i, j, shared by the normal and tangential parts
// of the contact law: r_ij = r_i - r_j (minimum image), r = |r_ij| < s, n = r_ij / r and
// t = (-n_y, n_x), the normal turned by +90 degrees.
struct ContactGeometry {
  double dx, dy;  // r_ij
  double r;
  double nx, ny;  // n
  double s;       // contact distance (sigma_i + sigma_j) / 2
};

// Dynamic friction: a tangential damping force at each contact,
//   F_t,i = -b_t v_t t (on i; +b_t v_t t on j),
//   v_t = (v_i - v_j) . t - (R_i omega_i + R_j omega_j),
// the tangential relative velocity of the contact points (omega about z, R = sigma / 2),
// acting at the centre of the overlap, a_i = R_i - (s - r) / 2 from the centre of i, so
// that the torques are tau_i = -a_i F_t and tau_j = -a_j F_t (F_t = -b_t v_t, the force on
// i along t). This is LAMMPS' pair granular 'tangential
// linear_nohistory' with 'damping velocity' (eta_t = x_gamma_t eta_n = b_t) and no Coulomb
// limit: the same v_t (with R_i) and the same lever arms, which sum to r, so that orbital
// plus spin angular momentum is conserved exactly. Unit masses: a disk of diameter sigma has
// moment of inertia sigma^2 / 8 (uniform disk, m sigma^2 / 8).
struct TangentialDampedContact {
  double b_t = 0.0;

  static double tangential_velocity(const ContactGeometry& contact, double dvx, double dvy,
                                    double radius_i, double omega_i, double radius_j,
                                    double omega_j) {
    return -dvx * contact.ny + dvy * contact.nx - (radius_i * omega_i + radius_j * omega_j);
  }
  // Component along t of the force on i.
  double force(double tangential_velocity) const { return -b_t * tangential_velocity; }
  // Distance from a centre of radius `radius` to the contact point.
  static double lever_arm(const ContactGeometry& contact, double radius) {
    return radius - 0.5 * (contact.s - contact.r);
  }
};

// Moment of inertia of a uniform disk of unit mass and diameter sigma: sigma^2 / 8.
inline double disk_moment_of_inertia(double diameter) {
  return 0.125 * diameter * diameter;
}

}  // namespace shearflow
