#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "checkpoint.hpp"
#include "couette_cells.hpp"
#include "couette_checkpoint.hpp"
#include "couette_forces.hpp"
#include "couette_neighbor_list.hpp"
#include "couette_packing.hpp"
#include "couette_simulation.hpp"
#include "export.hpp"
#include "ring_drive.hpp"
#include "rng.hpp"
#include "simulation.hpp"

namespace shearflow {
namespace {

using testing::collect;
using testing::same_bits;

ExperimentSpec small_cell(double t_end) {
  return testing::small_couette_cell(t_end);
}

void expect_identical(const Sample& a, const Sample& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.v_theta, b.v_theta);
  EXPECT_EQ(a.v_r, b.v_r);
  EXPECT_EQ(a.dv_theta2, b.dv_theta2);
  EXPECT_EQ(a.phi, b.phi);
  EXPECT_EQ(a.tracers, b.tracers);
  for (auto field :
       {&Sample::time, &Sample::torque_inner, &Sample::torque_outer, &Sample::rotations,
        &Sample::kinetic_energy, &Sample::potential_energy, &Sample::contact_number}) {
    EXPECT_TRUE(same_bits(a.*field, b.*field));
  }
}

// Every pair (i < j, not both ring) with r < limit(s_ij), by brute force.
std::set<std::pair<int, int>> brute_force_pairs(const ParticleSystem& system, double extra) {
  std::set<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < system.size(); ++i) {
    for (std::size_t j = i + 1; j < system.size(); ++j) {
      if (system.is_wall(i) && system.is_wall(j)) continue;
      const double s = 0.5 * (system.diameter[i] + system.diameter[j]) + extra;
      const double dx = system.x[i] - system.x[j];
      const double dy = system.y[i] - system.y[j];
      if (dx * dx + dy * dy < s * s) pairs.insert({static_cast<int>(i), static_cast<int>(j)});
    }
  }
  return pairs;
}

std::set<std::pair<int, int>> listed_pairs(const CouetteNeighborList& list) {
  std::set<std::pair<int, int>> pairs;
  for (std::size_t p = 0; p < list.pair_count(); ++p) pairs.insert({list.first[p], list.second[p]});
  return pairs;
}

TEST(CouettePacking, CutsRingsAtTheRadiiAndKeepsTheMixAndPhi) {
  const ExperimentSpec spec = small_cell(1.0);
  Rng rng(spec.seed);
  const CouettePacking packing = prepare_couette_packing(spec, rng);
  const ParticleSystem& s = packing.system;
  EXPECT_TRUE(packing.quench.converged);
  EXPECT_NEAR(packing.packing_fraction, spec.phi, 2e-3);  // N rounded to an even count
  std::size_t large = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double r = std::hypot(s.x[i], s.y[i]);
    large += s.diameter[i] > 1.2;
    switch (s.role[i]) {
      case ParticleRole::Bulk:
        EXPECT_TRUE(r >= spec.R_1 && r <= spec.R_2) << i;
        break;
      case ParticleRole::InnerRing:
        EXPECT_LT(r, spec.R_1);
        break;
      case ParticleRole::OuterRing:
        EXPECT_GT(r, spec.R_2);
        break;
      default:
        ADD_FAILURE() << "planar role in a Couette cell";
    }
  }
  EXPECT_EQ(2 * large, s.size());
  // Each ring is two large diameters thick and full: its area fraction near phi.
  EXPECT_GT(s.count(ParticleRole::InnerRing), 30u);
  EXPECT_GT(s.count(ParticleRole::OuterRing), 100u);
  ASSERT_EQ(packing.tracers.size(), 4u);
  for (std::int32_t t : packing.tracers) EXPECT_EQ(s.role[t], ParticleRole::Bulk);
  // The first two tracers lie farther out than the last two.
  auto radius = [&](std::int32_t i) { return std::hypot(s.x[i], s.y[i]); };
  EXPECT_GT(radius(packing.tracers[1]), spec.R_2 - 3.0);
  EXPECT_LT(radius(packing.tracers[2]), spec.R_1 + 3.0);
}

TEST(RingDrive, ARingWithNoBulkRotatesRigidlyAtOmegaR) {
  // Rings alone: random disks in the two annuli, no bulk particle at all.
  ExperimentSpec spec = small_cell(1.0);
  ParticleSystem system;
  Rng rng(3);
  for (int k = 0; k < 60; ++k) {
    const bool inner = k < 20;
    const double r = inner ? 1.2 + 2.6 * rng.uniform() : 12.2 + 2.6 * rng.uniform();
    const double theta = 2.0 * M_PI * rng.uniform();
    system.x.push_back(r * std::cos(theta));
    system.y.push_back(r * std::sin(theta));
    system.diameter.push_back(k % 2 ? 1.4 : 1.0);
    system.role.push_back(inner ? ParticleRole::InnerRing : ParticleRole::OuterRing);
  }
  system.vx.assign(60, 0.0);
  system.vy.assign(60, 0.0);
  system.fx.assign(60, 0.0);
  system.fy.assign(60, 0.0);
  const RingDrive drive(spec, system);
  EXPECT_EQ(drive.bulk_count(), 0u);
  const ParticleSystem start = system;
  const RingState state = drive.initial_state(system);
  for (double t : {0.04, 100.0, 5000.0, 50265.48}) {
    drive.move(system, state, t);
    for (std::size_t i = 0; i < 60; ++i) {
      const double r = std::hypot(start.x[i], start.y[i]);
      EXPECT_NEAR(std::hypot(system.x[i], system.y[i]), r, 1e-12 * r);
      const bool inner = i < 20;
      // Velocity Omega z x r on the inner ring, zero on the outer one.
      const double omega = inner ? spec.Omega : 0.0;
      EXPECT_NEAR(system.vx[i], -omega * system.y[i], 1e-15);
      EXPECT_NEAR(system.vy[i], omega * system.x[i], 1e-15);
      EXPECT_NEAR(std::hypot(system.vx[i], system.vy[i]), omega * r, 1e-14);
      // Angle turned: Omega t on the inner ring (mod 2 pi), none on the outer.
      const double turned = std::remainder(
          std::atan2(system.y[i], system.x[i]) - std::atan2(start.y[i], start.x[i]) - omega * t,
          2.0 * M_PI);
      EXPECT_NEAR(turned, 0.0, 1e-9) << "t = " << t;
      for (std::size_t j = 0; j < i; ++j) {
        if ((j < 20) != inner) continue;
        const double before = std::hypot(start.x[i] - start.x[j], start.y[i] - start.y[j]);
        const double after = std::hypot(system.x[i] - system.x[j], system.y[i] - system.y[j]);
        EXPECT_NEAR(after, before, 1e-11) << i << ", " << j << " at t = " << t;
      }
    }
  }
}

TEST(CouetteNeighborList, MatchesBruteForceInTheAnnulusWithTheRingsMoving) {
  Simulation simulation(small_cell(400.0));
  CouetteNeighborList list;
  list.build(simulation.system());
  EXPECT_EQ(listed_pairs(list),
            brute_force_pairs(simulation.system(), CouetteNeighborList::kDefaultSkin));
  std::uint64_t checks = 0;
  while (!simulation.finished()) {
    simulation.advance(25, {});  // the inner ring moves 0.2 per unit time
    const ParticleSystem& system = simulation.system();
    if (list.update(system)) {
      // Just built: exactly the pairs within s_ij + skin, no ring-ring pair.
      EXPECT_EQ(listed_pairs(list), brute_force_pairs(system, CouetteNeighborList::kDefaultSkin));
    }
    // Between builds: every overlapping pair is listed.
    const auto listed = listed_pairs(list);
    for (const auto& pair : brute_force_pairs(system, 0.0)) {
      EXPECT_TRUE(listed.count(pair)) << pair.first << ", " << pair.second;
    }
    ++checks;
  }
  EXPECT_GT(list.builds(), 5u);
  EXPECT_GT(checks, 100u);
  for (std::size_t p = 0; p < list.pair_count(); ++p) {
    EXPECT_FALSE(simulation.system().is_wall(list.first[p]) &&
                 simulation.system().is_wall(list.second[p]));
  }
}

TEST(CouetteSimulation, SamplesCarryRadialProfilesRotationsAndTracers) {
  const ExperimentSpec spec = small_cell(20.0);
  Simulation simulation(spec);
  const std::vector<Sample> samples = collect(simulation);
  ASSERT_EQ(samples.size(), 10u);
  const Sample& last = samples.back();
  EXPECT_EQ(last.v_theta.size(), 4u);
  EXPECT_EQ(last.dv_theta2.size(), 4u);
  EXPECT_EQ(last.v_r.size(), 4u);
  EXPECT_EQ(last.phi.size(), 4u);
  EXPECT_TRUE(last.v_x.empty());
  EXPECT_EQ(last.tracers.size(), 8u);
  EXPECT_NEAR(last.rotations, spec.Omega * 20.0 / (2.0 * M_PI), 1e-12);
  EXPECT_DOUBLE_EQ(simulation.rotations(), last.rotations);
  EXPECT_EQ(last.bin_height, 2.0);
  // The ring drags the first bin counter-clockwise, and pushes back on the ring.
  EXPECT_GT(last.v_theta[0], 0.0);
  EXPECT_LT(last.torque_inner, 0.0);
  for (double phi : last.phi) EXPECT_TRUE(phi > 0.6 && phi < 0.95) << phi;
}

TEST(CouetteCheckpoint, RoundTripsTheState) {
  Simulation simulation(small_cell(10.0));
  simulation.advance(137, {});
  const auto bytes = simulation.checkpoint();
  const CouetteState state = decode_couette_checkpoint(bytes);
  EXPECT_EQ(state.step, 137u);
  EXPECT_EQ(state.spec.geometry, Geometry::Couette);
  EXPECT_EQ(state.system.x, simulation.system().x);
  EXPECT_EQ(state.tracers.size(), 4u);
  EXPECT_EQ(encode_couette_checkpoint(state), bytes);
  const CheckpointInfo info = inspect_checkpoint(bytes);
  EXPECT_EQ(info.format_version, kCouetteCheckpointFormatVersion);
  EXPECT_EQ(info.step, 137u);
  EXPECT_EQ(info.spec.R_2, 12.0);
  EXPECT_THROW(decode_checkpoint(bytes), std::invalid_argument);  // not a planar state
}

TEST(CouetteCheckpoint, ResumeIsBitExactMidInterval) {
  const ExperimentSpec spec = small_cell(12.0);
  Simulation straight(spec);
  const std::vector<Sample> reference = collect(straight);
  Simulation first(spec);
  std::vector<Sample> resumed = collect(first, 113);  // mid-interval, mid-list
  Simulation second = Simulation::resume(spec, first.checkpoint());
  EXPECT_EQ(second.step(), 113u);
  for (const Sample& s : collect(second)) resumed.push_back(s);
  ASSERT_EQ(resumed.size(), reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) expect_identical(resumed[k], reference[k]);
  EXPECT_EQ(second.checkpoint(), straight.checkpoint());
}

TEST(CouetteCheckpoint, LaterTEndExtendsTheSameTrajectory) {
  Simulation long_run(small_cell(16.0));
  const std::vector<Sample> reference = collect(long_run);
  Simulation short_run(small_cell(8.0));
  std::vector<Sample> samples = collect(short_run);
  EXPECT_TRUE(short_run.finished());
  Simulation extended = Simulation::resume(small_cell(16.0), short_run.checkpoint());
  for (const Sample& s : collect(extended)) samples.push_back(s);
  ASSERT_EQ(samples.size(), reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) expect_identical(samples[k], reference[k]);
  EXPECT_EQ(extended.checkpoint(), long_run.checkpoint());
}

TEST(CouetteCheckpoint, CheckpointOfAnotherSpecIsRefusedNamingTheKey) {
  Simulation simulation(small_cell(2.0));
  simulation.advance(10, {});
  ExperimentSpec other = small_cell(2.0);
  other.Omega = 0.02;
  try {
    Simulation::resume(other, simulation.checkpoint());
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("'Omega'"), std::string::npos) << error.what();
  }
  auto bytes = simulation.checkpoint();
  bytes[bytes.size() / 2] ^= 0x10;
  EXPECT_THROW(Simulation::resume(small_cell(2.0), bytes), std::invalid_argument);
}

TEST(CouetteExport, WritesRingsAsTheirOwnTypesAboutTheCentre) {
  Simulation simulation(small_cell(1.0));
  const ParticleSystem& system = simulation.system();
  std::ostringstream lammps, xyz;
  write_lammps_data(lammps, system);
  write_extended_xyz(xyz, system, simulation.time());
  EXPECT_NE(lammps.str().find("Couette cell"), std::string::npos);
  EXPECT_NE(lammps.str().find(std::to_string(system.size()) + " atoms"), std::string::npos);
  EXPECT_NE(xyz.str().find("pbc=\"F F F\""), std::string::npos);
  std::size_t inner = 0, outer = 0;
  std::istringstream lines(xyz.str());
  std::string line;
  while (std::getline(lines, line)) {
    inner += line.rfind("IR ", 0) == 0;
    outer += line.rfind("OR ", 0) == 0;
  }
  EXPECT_EQ(inner, system.count(ParticleRole::InnerRing));
  EXPECT_EQ(outer, system.count(ParticleRole::OuterRing));
}

}  // namespace
}  // namespace shearflow
