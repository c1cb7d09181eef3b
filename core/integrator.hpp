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
    kick_drift(system.x.data(), system.y.data(), system.vx.data(), system.vy.data(),
               system.fx.data(), system.fy.data(), bulk, 0.5 * dt_, dt_);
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
  // Half kick and drift of particles [0, n). The arrays as restrict parameters, so that
  // the compiler vectorises the loop also where it is inlined.
  static void kick_drift(double* __restrict x, double* __restrict y, double* __restrict vx,
                         double* __restrict vy, const double* __restrict fx,
                         const double* __restrict fy, std::size_t n, double half_dt, double dt) {
    for (std::size_t i = 0; i < n; ++i) {
      vx[i] += half_dt * fx[i];
      vy[i] += half_dt * fy[i];
      x[i] += dt * vx[i];
      y[i] += dt * vy[i];
    }
  }

  double dt_;
};

}  // namespace shearflow
