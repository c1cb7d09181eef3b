// Dynamic friction (b_t): the tangential damping of contact_law.hpp in the force loop and
// the integrator, against cases of known answer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "checkpoint.hpp"
#include "json/spec_json.hpp"
#include "simulation.hpp"
#include "spec.hpp"
#include "test_systems.hpp"

namespace shearflow {
namespace {

// Advances a free pair (all bulk) with the engine's list, forces and rotation.
void run_pair(ParticleSystem& system, const ForceCompute& forces, double dt, int steps) {
  NeighborList list;
  const VelocityVerlet integrator(dt);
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

// Orbital (about the origin) plus spin angular momentum, unit masses.
double angular_momentum(const ParticleSystem& system) {
  double total = 0.0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    total += system.x[i] * system.vy[i] - system.y[i] * system.vx[i] +
             disk_moment_of_inertia(system.diameter[i]) * system.omega[i];
  }
  return total;
}

struct ObliqueOutcome {
  double normal_restitution;      // -(v_n after) / (v_n before)
  double tangential_restitution;  // (v_t after) / (v_t before), contact points
};

// Disk 1 at rest, disk 0 approaching along x with relative normal speed v_n and a
// tangential speed v_t (along y), the line of centres along x at contact.
ObliqueOutcome oblique_collision(double d0, double d1, double b_n, double b_t, double dt) {
  const double s = 0.5 * (d0 + d1);
  const double v_n = 0.002, v_t = 0.0002;
  const double gap = 0.1;
  const double time_to_contact = gap / v_n;
  // Start so that the centres line up along x when the disks touch.
  ParticleSystem system =
      testing::two_disks(d0, d1, 10.0, 10.0 - v_t * time_to_contact, 10.0 + s + gap, 10.0);
  system.vx = {v_n, 0.0};
  system.vy = {v_t, 0.0};
  const ForceCompute forces(b_n, b_t);
  run_pair(system, forces, dt, static_cast<int>((time_to_contact + 12.0) / dt));
  const double dx = system.x[0] - system.x[1], dy = system.y[0] - system.y[1];
  EXPECT_GT(std::hypot(dx, dy), s) << "the disks must have separated";
  // In free flight the relative angular momentum dx dv_y - dy dv_x = r (dv . t) and |dv|
  // stay constant, so the velocities at the end of the contact (r = s) follow from the
  // final state: dv . t = L / s, dv . n = sqrt(|dv|^2 - (L / s)^2).
  const double dvx = system.vx[0] - system.vx[1], dvy = system.vy[0] - system.vy[1];
  const double orbital = (dx * dvy - dy * dvx) / s;
  const double normal_after = std::sqrt(dvx * dvx + dvy * dvy - orbital * orbital);
  const double tangential_after =
      orbital - (0.5 * d0 * system.omega[0] + 0.5 * d1 * system.omega[1]);
  // Before: n = (-1, 0) from 1 to 0, t = (0, -1); v_0 - v_1 = (v_n, v_t).
  return {normal_after / v_n, tangential_after / (-v_t)};
}

// Damped oscillator of reduced mass 1/2 and stiffness 1/s^2: the contact lasts
// pi / omega_d, e_n = exp(-gamma pi / omega_d), gamma = b_n / (2 mu), omega_d^2 = k/mu -
// gamma^2. The tangential velocity of the contact points g obeys g' = -b_t g (1/m_i + 1/m_j +
// R_i^2 / I_i + R_j^2 / I_j) = -6 b_t g (R^2 / I = 2 for every uniform disk), so that
// e_t = exp(-6 b_t pi / omega_d), up to the lever arms' (R - delta/2) and the line of
// centres' turn during the contact, both of order delta / s (1e-3 at v_n = 0.002; 5e-2 in
// the exponent at v_n = 0.02, from an RK4 integration of the same equations), and the
// half-step velocities the damping sees (O(b_t dt): 1 % in the exponent at b_t = 0.2).
struct AnalyticOblique {
  double normal, tangential;
};
AnalyticOblique analytic_oblique(double d0, double d1, double b_n, double b_t) {
  const double s = 0.5 * (d0 + d1);
  const double gamma = b_n;  // b_n / (2 mu), mu = 1/2
  const double omega_d = std::sqrt(2.0 / (s * s) - gamma * gamma);
  const double contact_time = M_PI / omega_d;
  return {std::exp(-gamma * contact_time), std::exp(-6.0 * b_t * contact_time)};
}

const double kDt = ExperimentSpec{}.dt;

TEST(DynamicFriction, ObliqueCollisionMatchesNormalAndTangentialRestitution) {
  const double diameters[3][2] = {{1.0, 1.0}, {1.0, 1.4}, {1.4, 1.4}};
  for (const auto& pair : diameters) {
    for (double b_t : {0.01, 0.05, 0.2}) {
      const ObliqueOutcome measured = oblique_collision(pair[0], pair[1], 0.0375, b_t, kDt);
      const AnalyticOblique expected = analytic_oblique(pair[0], pair[1], 0.0375, b_t);
      // Tolerances: 0.005 in e_n as the head-on tests; 2 % in the exponent ln e_t.
      EXPECT_NEAR(measured.normal_restitution, expected.normal, 0.005)
          << pair[0] << "-" << pair[1] << " b_t " << b_t;
      EXPECT_NEAR(std::log(measured.tangential_restitution) / std::log(expected.tangential), 1.0,
                  0.02)
          << pair[0] << "-" << pair[1] << " b_t " << b_t << ": e_t "
          << measured.tangential_restitution << ", expected " << expected.tangential;
    }
  }
}

TEST(DynamicFriction, WithoutTangentialDampingTheTangentialVelocityIsKept) {
  const ObliqueOutcome measured = oblique_collision(1.0, 1.4, 0.0375, 0.0, kDt);
  EXPECT_NEAR(measured.tangential_restitution, 1.0, 1e-3);
}

TEST(DynamicFriction, IsolatedPairConservesOrbitalPlusSpinAngularMomentum) {
  // Off-centre collision with spins of both signs: torques of the tangential force plus
  // the orbital torque cancel pair by pair (lever arms summing to r), and every kick and
  // drift of velocity Verlet conserves L exactly, so only rounding remains.
  ParticleSystem system = testing::two_disks(1.0, 1.4, 10.0, 10.0, 11.25, 10.4);
  system.vx = {0.05, -0.03};
  system.vy = {0.01, -0.02};
  system.omega = {0.3, -0.1};
  const double before = angular_momentum(system);
  run_pair(system, ForceCompute(0.0375, 0.1), kDt, 1500);
  EXPECT_NE(system.omega[0], 0.3);                       // the contact did exert a torque
  EXPECT_NEAR(angular_momentum(system), before, 1e-12);  // |L| = 0.3
}

TEST(DynamicFriction, ZeroTangentialDampingLeavesTorquesUntouched) {
  ParticleSystem with = testing::random_disks(200, 0.85, 3);
  for (std::size_t i = 0; i < with.size(); ++i) with.vx[i] = 0.01 * std::sin(1.0 * i);
  ParticleSystem without = with;
  NeighborList list;
  list.build(with);
  ForceCompute(0.0375).compute(without, list);
  ForceCompute(0.0375, 0.0).compute(with, list);
  EXPECT_EQ(with.fx, without.fx);
  EXPECT_EQ(with.fy, without.fy);
  EXPECT_EQ(with.torque, std::vector<double>(with.size(), 0.0));
}

ExperimentSpec small_cell() {
  ExperimentSpec spec;
  spec.phi = 0.9;
  spec.seed = 5;
  spec.u = 0.364;
  spec.L_y = 16.0;
  spec.aspect = 0.6;
  spec.t_end = 20.0;
  spec.sample_interval = 2.0;
  return spec;
}

std::vector<Sample> samples_of(const ExperimentSpec& spec) {
  Simulation simulation(spec);
  std::vector<Sample> samples;
  simulation.advance(UINT64_MAX, [&](const Sample& s) { samples.push_back(s); });
  return samples;
}

TEST(DynamicFriction, SpecWithoutBtAndSpecWithBtZeroRunBitForBitAlike) {
  // Both against the force loop as it is (the tangential pass is skipped at b_t = 0).
  const nlohmann::json without = spec_to_json(small_cell());
  nlohmann::json with = without;
  with["b_t"] = 0.0;
  const ExperimentSpec a = spec_from_json(without), b = spec_from_json(with);
  EXPECT_EQ(canonical_trajectory(a), canonical_trajectory(b));
  EXPECT_EQ(canonical_trajectory(a).find("b_t"), std::string::npos);
  Simulation first(a), second(b);
  first.advance(UINT64_MAX, nullptr);
  second.advance(UINT64_MAX, nullptr);
  EXPECT_EQ(first.checkpoint(), second.checkpoint());
  EXPECT_EQ(first.system().omega, std::vector<double>(first.system().size(), 0.0));
  const auto sa = samples_of(a), sb = samples_of(b);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t k = 0; k < sa.size(); ++k) {
    EXPECT_EQ(sa[k].v_x, sb[k].v_x);
    EXPECT_EQ(std::memcmp(&sa[k].shear_stress, &sb[k].shear_stress, sizeof(double)), 0);
  }
}

TEST(DynamicFriction, FrictionChangesTheTrajectoryAndSpinsTheBulkOnly) {
  ExperimentSpec spec = small_cell();
  spec.b_t = 0.05;
  Simulation simulation(spec);
  simulation.advance(UINT64_MAX, nullptr);
  const ParticleSystem& system = simulation.system();
  double spin = 0.0;
  for (std::size_t i = 0; i < system.size(); ++i) {
    if (system.is_wall(i)) {
      EXPECT_EQ(system.omega[i], 0.0) << "wall particle " << i;  // translating walls
    } else {
      spin += std::abs(system.omega[i]);
    }
  }
  EXPECT_GT(spin, 0.0);
  EXPECT_NE(canonical_trajectory(spec), canonical_trajectory(small_cell()));
  EXPECT_NE(canonical_trajectory(spec).find("\"b_t\""), std::string::npos);
}

TEST(DynamicFriction, BadBtIsRefusedNamingTheKey) {
  for (double bad : {-0.1, std::nan(""), HUGE_VAL, 11.0}) {
    ExperimentSpec spec = small_cell();
    spec.b_t = bad;
    try {
      spec.validate();
      FAIL() << "accepted b_t = " << bad;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("'b_t'"), std::string::npos) << error.what();
    }
  }
  nlohmann::json object = spec_to_json(small_cell());
  object["b_t"] = "strong";
  try {
    spec_from_json(object);
    FAIL() << "accepted a string b_t";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'b_t'"), std::string::npos) << error.what();
  }
  object["b_t"] = -1;
  EXPECT_THROW(spec_from_json(object), std::invalid_argument);
}

TEST(DynamicFriction, OlderSpecsKeepTheirCanonicalForm) {
  // The keys of the canonical form before b_t and bulk_temperature: none is added at 0.
  const nlohmann::json canonical = nlohmann::json::parse(canonical_spec(small_cell()));
  std::vector<std::string> keys;
  for (const auto& item : canonical.items()) keys.push_back(item.key());
  const std::vector<std::string> expected = {
      "L_y",    "amplitude", "aspect", "b_n", "bin_height",   "dt",
      "engine", "mode",      "omega",  "phi", "protocol",     "sample_interval",
      "seed",   "stress",    "t_end",  "u",   "vibrated_wall"};
  EXPECT_EQ(keys, expected);
}

}  // namespace
}  // namespace shearflow
