// Dynamic friction (b_t) in the Couette cell: the planar cell's tangential damping
// (contact_law.hpp) in the Couette force loop, the bulk's spins, the rings spinning with
// their ring, and the checkpoint that carries the spins.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "couette_cells.hpp"
#include "couette_checkpoint.hpp"
#include "couette_forces.hpp"
#include "couette_neighbor_list.hpp"
#include "export.hpp"
#include "force_compute.hpp"
#include "integrator.hpp"
#include "json/spec_json.hpp"
#include "neighbor_list.hpp"
#include "ring_drive.hpp"
#include "rng.hpp"
#include "simulation.hpp"
#include "test_systems.hpp"

namespace shearflow {
namespace {

constexpr double kDt = 0.01;

using testing::collect;
using testing::same_bits;

ExperimentSpec small_cell(double t_end, double b_t) {
  return testing::small_couette_cell(t_end, b_t);
}

void expect_identical(const Sample& a, const Sample& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.v_theta, b.v_theta);
  EXPECT_EQ(a.dv_theta2, b.dv_theta2);
  EXPECT_EQ(a.tracers, b.tracers);
  for (auto field : {&Sample::torque_inner, &Sample::torque_outer, &Sample::kinetic_energy,
                     &Sample::potential_energy, &Sample::contact_number}) {
    EXPECT_TRUE(same_bits(a.*field, b.*field));
  }
}

// Orbital (about the centre) plus spin angular momentum, unit masses.
double angular_momentum(const ParticleSystem& system) {
  double total = 0.0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    total += system.x[i] * system.vy[i] - system.y[i] * system.vx[i] +
             disk_moment_of_inertia(system.diameter[i]) * system.omega[i];
  }
  return total;
}

TEST(CouetteFriction, SpecWithBtZeroRunsBitForBitAsTheSpecWithoutIt) {
  // The frictionless loop is the one before b_t was accepted in the Couette cell: same
  // canonical form (no "b_t"), same checkpoint bytes (no spins), same samples.
  const nlohmann::json without = spec_to_json(small_cell(8.0, 0.0));
  EXPECT_FALSE(without.contains("b_t"));
  nlohmann::json with = without;
  with["b_t"] = 0.0;
  const ExperimentSpec a = spec_from_json(without), b = spec_from_json(with);
  EXPECT_EQ(canonical_trajectory(a), canonical_trajectory(b));
  Simulation first(a), second(b);
  const std::vector<Sample> sa = collect(first), sb = collect(second);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t k = 0; k < sa.size(); ++k) expect_identical(sa[k], sb[k]);
  EXPECT_EQ(first.checkpoint(), second.checkpoint());
  // Nothing spins, the rings included, and the checkpoint carries no spins.
  EXPECT_EQ(first.system().omega, std::vector<double>(first.system().size(), 0.0));
  EXPECT_EQ(first.system().torque, std::vector<double>(first.system().size(), 0.0));
  // With friction the file is longer by exactly the two vectors (a length and n doubles).
  Simulation friction(small_cell(8.0, 0.05));
  const std::size_t spins = 2 * (8 + 8 * first.system().size());
  EXPECT_EQ(friction.checkpoint().size(), first.checkpoint().size() + spins);
}

TEST(CouetteFriction, FrictionSpinsTheBulkAndTheInnerRingAtOmega) {
  const ExperimentSpec spec = small_cell(20.0, 0.05);
  EXPECT_NE(canonical_trajectory(spec).find("\"b_t\""), std::string::npos);
  Simulation simulation(spec);
  const std::vector<Sample> samples = collect(simulation);
  const ParticleSystem& system = simulation.system();
  double bulk_spin = 0.0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    switch (system.role[i]) {
      case ParticleRole::InnerRing:
        EXPECT_EQ(system.omega[i], spec.Omega) << i;  // a rigid body: spins as it orbits
        break;
      case ParticleRole::OuterRing:
        EXPECT_EQ(system.omega[i], 0.0) << i;
        break;
      default:
        bulk_spin += std::abs(system.omega[i]);
    }
  }
  EXPECT_GT(bulk_spin, 0.0);
  // The ring still drags the first bin along and is held back by the bulk.
  EXPECT_GT(samples.back().v_theta[0], 0.0);
  EXPECT_LT(samples.back().torque_inner, 0.0);
  Simulation frictionless(small_cell(20.0, 0.0));
  const std::vector<Sample> reference = collect(frictionless);
  EXPECT_NE(samples.back().v_theta, reference.back().v_theta);
}

TEST(CouetteFriction, LammpsExportCarriesTheSpins) {
  // The Velocities section's last column is omega: Omega on every inner-ring particle
  // with friction, 0 everywhere without it.
  for (double b_t : {0.0, 0.05}) {
    Simulation simulation(small_cell(1.0, b_t));
    const ParticleSystem& system = simulation.system();
    std::ostringstream lammps;
    write_lammps_data(lammps, system);
    std::istringstream lines(lammps.str().substr(lammps.str().find("Velocities")));
    std::string line;
    std::getline(lines, line);
    std::size_t rows = 0;
    double id = 0, vx = 0, vy = 0, vz = 0, wx = 0, wy = 0, wz = 0;
    while (lines >> id >> vx >> vy >> vz >> wx >> wy >> wz) {
      const std::size_t i = static_cast<std::size_t>(id) - 1;
      EXPECT_EQ(wz, system.omega[i]) << i;
      const bool inner = system.role[i] == ParticleRole::InnerRing;
      const double ring_spin = b_t > 0.0 && inner ? 0.05 : 0.0;  // Omega on the inner ring
      if (system.role[i] != ParticleRole::Bulk) {
        EXPECT_EQ(wz, ring_spin) << i;
      }
      ++rows;
    }
    EXPECT_EQ(rows, system.size());
  }
}

TEST(CouetteFriction, ResumeIsBitExactWithSpinsAlsoToALaterTEnd) {
  const ExperimentSpec spec = small_cell(12.0, 0.05);
  Simulation straight(spec);
  const std::vector<Sample> reference = collect(straight);
  Simulation first(spec);
  std::vector<Sample> resumed = collect(first, 113);  // mid-interval, mid-list
  const CouetteState state = decode_couette_checkpoint(first.checkpoint());
  EXPECT_EQ(state.system.omega, first.system().omega);
  EXPECT_EQ(state.system.torque, first.system().torque);
  Simulation second = Simulation::resume(spec, first.checkpoint());
  for (const Sample& s : collect(second)) resumed.push_back(s);
  ASSERT_EQ(resumed.size(), reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) expect_identical(resumed[k], reference[k]);
  EXPECT_EQ(second.checkpoint(), straight.checkpoint());

  // Finished at t_end = 12, continued to 20: the run straight to 20.
  Simulation long_run(small_cell(20.0, 0.05));
  const std::vector<Sample> longer = collect(long_run);
  Simulation extended = Simulation::resume(small_cell(20.0, 0.05), straight.checkpoint());
  std::vector<Sample> samples = reference;
  for (const Sample& s : collect(extended)) samples.push_back(s);
  ASSERT_EQ(samples.size(), longer.size());
  for (std::size_t k = 0; k < longer.size(); ++k) expect_identical(samples[k], longer[k]);
  EXPECT_EQ(extended.checkpoint(), long_run.checkpoint());

  // A frictionless spec does not continue a run with friction, and names the key.
  try {
    Simulation::resume(small_cell(20.0, 0.0), straight.checkpoint());
    FAIL() << "resumed a b_t = 0.05 checkpoint with b_t = 0";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'b_t'"), std::string::npos) << error.what();
  }
}

TEST(CouetteFriction, RigidRingWithFrictionAndNoBulkKeepsItsShapeAndSpinsAtOmega) {
  // The rings alone (no bulk), with friction: the inner ring's particles orbit and spin at
  // Omega, the outer ring's do neither, the distances within a ring stay (to rounding of
  // the rotation, 1e-11), and no pair is listed, so no force or torque acts.
  const ExperimentSpec spec = small_cell(1.0, 0.05);
  ParticleSystem system;
  Rng rng(3);
  constexpr std::size_t n = 60, inner_count = 20;
  system.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const bool inner = k < inner_count;
    const double r = inner ? 1.2 + 2.6 * rng.uniform() : 12.2 + 2.6 * rng.uniform();
    const double theta = 2.0 * M_PI * rng.uniform();
    system.x[k] = r * std::cos(theta);
    system.y[k] = r * std::sin(theta);
    system.diameter[k] = k % 2 ? 1.4 : 1.0;
    system.role[k] = inner ? ParticleRole::InnerRing : ParticleRole::OuterRing;
  }
  const RingDrive drive(spec, system);
  const CouetteForces forces(spec.b_n, spec.b_t);
  CouetteNeighborList list;
  const ParticleSystem start = system;
  const RingState state = drive.initial_state(system);
  list.build(system);
  for (double t : {0.04, 100.0, 5000.0, 50265.48}) {
    drive.move(system, state, t);
    list.update(system);
    EXPECT_EQ(list.pair_count(), 0u);
    forces.compute(system, list);
    for (std::size_t i = 0; i < n; ++i) {
      const bool inner = i < inner_count;
      EXPECT_EQ(system.omega[i], inner ? spec.Omega : 0.0) << i << " at t = " << t;
      EXPECT_EQ(system.torque[i], 0.0);
      EXPECT_EQ(system.fx[i], 0.0);
      for (std::size_t j = 0; j < i; ++j) {
        if ((j < inner_count) != inner) continue;
        const double before = std::hypot(start.x[i] - start.x[j], start.y[i] - start.y[j]);
        const double after = std::hypot(system.x[i] - system.x[j], system.y[i] - system.y[j]);
        EXPECT_NEAR(after, before, 1e-11) << i << ", " << j << " at t = " << t;
      }
    }
  }
}

// Advances an all-bulk system with the Couette list and forces, spins integrated.
void run_couette(ParticleSystem& system, const CouetteForces& forces, int steps) {
  CouetteNeighborList list;
  const VelocityVerlet integrator(kDt);
  list.build(system);
  forces.compute(system, list);
  for (int k = 0; k < steps; ++k) {
    integrator.first_half(system, system.size());
    integrator.rotation_half(system, system.size());
    list.update(system);
    forces.compute(system, list);
    integrator.second_half(system, system.size());
    integrator.rotation_half(system, system.size());
  }
}

TEST(CouetteFriction, IsolatedPairInTheAnnulusConservesOrbitalPlusSpinAngularMomentum) {
  // friction_test's off-centre collision, moved into the annulus (r ~ 8 from the centre,
  // between R_1 = 4 and R_2 = 12, no ring): the tangential torques plus the orbital torque
  // cancel pair by pair, so L about the centre (|L| ~ 0.5) keeps to rounding, 1e-12.
  ParticleSystem system = testing::two_disks(1.0, 1.4, 7.0, 0.0, 8.25, 0.4);
  system.vx = {0.05, -0.03};
  system.vy = {0.01, -0.02};
  system.omega = {0.3, -0.1};
  const double before = angular_momentum(system);
  run_couette(system, CouetteForces(0.0375, 0.1), 1500);
  EXPECT_NE(system.omega[0], 0.3);  // the contact did exert a torque
  EXPECT_NEAR(angular_momentum(system), before, 1e-12);
}

TEST(CouetteFriction, ForceLoopAppliesThePlanarCellsTangentialLaw) {
  // One touching pair, sliding and spinning: the Couette loop and the planar one
  // (ForceCompute) give the same forces and torques, to the rounding of n (1e-15).
  ParticleSystem planar = testing::two_disks(1.0, 1.4, 10.0, 10.0, 11.1, 10.3);
  planar.vx = {0.05, -0.03};
  planar.vy = {0.01, -0.02};
  planar.omega = {0.3, -0.1};
  ParticleSystem couette = planar;
  NeighborList planar_list;
  planar_list.build(planar);
  ForceCompute(0.0375, 0.1).compute(planar, planar_list);
  CouetteNeighborList couette_list;
  couette_list.build(couette);
  CouetteForces(0.0375, 0.1).compute(couette, couette_list);
  ASSERT_NE(planar.torque[0], 0.0);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(couette.fx[i], planar.fx[i], 1e-15) << i;
    EXPECT_NEAR(couette.fy[i], planar.fy[i], 1e-15) << i;
    EXPECT_NEAR(couette.torque[i], planar.torque[i], 1e-15) << i;
  }
  // Without b_t the tangential force is gone: the torques stay untouched.
  ParticleSystem frictionless = planar;
  frictionless.torque = {7.0, 7.0};
  CouetteForces(0.0375).compute(frictionless, couette_list);
  EXPECT_EQ(frictionless.torque, std::vector<double>({7.0, 7.0}));
  EXPECT_NE(frictionless.fy[0], couette.fy[0]);
}

TEST(CouetteFriction, BadBtIsRefusedNamingTheKey) {
  nlohmann::json object = spec_to_json(small_cell(10.0, 0.0));
  for (const nlohmann::json& bad :
       {nlohmann::json(-0.01), nlohmann::json(11.0), nlohmann::json("strong")}) {
    object["b_t"] = bad;
    try {
      spec_from_json(object);
      FAIL() << "accepted b_t = " << bad.dump();
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("'b_t'"), std::string::npos) << error.what();
    }
  }
  object["b_t"] = 0.0375;  // b_t = b_n
  EXPECT_EQ(spec_from_json(object).b_t, 0.0375);
  ExperimentSpec spec = small_cell(10.0, std::nan(""));
  try {
    spec.validate();
    FAIL() << "accepted b_t = nan";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'b_t'"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace shearflow
