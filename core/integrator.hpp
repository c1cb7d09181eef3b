#pragma once

#include <cstddef>

#include "contact_law.hpp"
#include "particle_system.hpp"

namespace shearflow {

// Velocity Verlet for the bulk particles (indices [0, bulk)), unit mass. A step is
// first_half (kick and drift), then the caller moves the walls and computes forces,
// then second_half (kick). The damping force therefore sees the half-step velocities,
// as in LAMMPS' Verlet integrator.
class VelocityVerlet {
 public:
  explicit VelocityVerlet(double dt) : dt_(dt) {}

  void first_half(ParticleSystem& system, std::size_t bulk) const {
    const double half_dt = 0.5 * dt_;
    const double dt = dt_;  // a local, so that the stores below cannot change it (vectorised)
    double* __restrict x = system.x.data();
    double* __restrict y = system.y.data();
    double* __restrict vx = system.vx.data();
    double* __restrict vy = system.vy.data();
    const double* __restrict fx = system.fx.data();
    const double* __restrict fy = system.fy.data();
    for (std::size_t i = 0; i < bulk; ++i) {
      vx[i] += half_dt * fx[i];
      vy[i] += half_dt * fy[i];
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
    }
  }

  void second_half(ParticleSystem& system, std::size_t bulk) const {
    const double half_dt = 0.5 * dt_;
    double* __restrict vx = system.vx.data();
    double* __restrict vy = system.vy.data();
    const double* __restrict fx = system.fx.data();
    const double* __restrict fy = system.fy.data();
    for (std::size_t i = 0; i < bulk; ++i) {
      vx[i] += half_dt * fx[i];
      vy[i] += half_dt * fy[i];
    }
  }

  // Half kick of the angular velocities of the bulk disks by their torques (dynamic
  // friction only), omega += dt/2 tau / I with I = sigma^2 / 8: called after first_half
  // and after second_half, as LAMMPS' fix nve/sphere (disc) does. Disks carry no
  // orientation: an isotropic disk's angle enters no force.
  void rotation_half(ParticleSystem& system, std::size_t bulk) const {
    const double half_dt = 0.5 * dt_;
    for (std::size_t i = 0; i < bulk; ++i) {
      system.omega[i] += half_dt * system.torque[i] / disk_moment_of_inertia(system.diameter[i]);
    }
  }

  double dt() const { return dt_; }

 private:
  double dt_;
};

}  // namespace shearflow
