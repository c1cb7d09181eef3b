#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "spec.hpp"
#include "test_systems.hpp"

namespace shearflow {
namespace {

using PairSet = std::set<std::pair<int, int>>;

// Every overlapping pair by brute force over all pairs, minimum image in the
// periodic directions, wall-wall pairs excluded.
PairSet brute_force_contacts(const ParticleSystem& s) {
  PairSet pairs;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      if (s.is_wall(i) && s.is_wall(j)) continue;
      double dx = s.x[i] - s.x[j];
      double dy = s.y[i] - s.y[j];
      dx -= s.box_x * std::round(dx / s.box_x);
      if (s.periodic_y) dy -= s.box_y * std::round(dy / s.box_y);
      const double sij = 0.5 * (s.diameter[i] + s.diameter[j]);
      if (dx * dx + dy * dy < sij * sij) pairs.insert({int(i), int(j)});
    }
  }
  return pairs;
}

// The overlapping pairs the list holds, each pair once (as (min, max)).
PairSet listed_contacts(const ParticleSystem& s, const NeighborList& list, bool& duplicate) {
  PairSet pairs;
  duplicate = false;
  for (std::size_t p = 0; p < list.pair_count(); ++p) {
    const int i = list.first[p], j = list.second[p];
    const double dx = s.x[i] - s.x[j] + list.shift_x[p];
    const double dy = s.y[i] - s.y[j] + list.shift_y[p];
    const double sij = 0.5 * (s.diameter[i] + s.diameter[j]);
    const auto key = std::pair{std::min(i, j), std::max(i, j)};
    if (dx * dx + dy * dy < sij * sij) duplicate |= !pairs.insert(key).second;
  }
  return pairs;
}

void jiggle(ParticleSystem& s, Rng& rng, double amount) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.is_wall(i)) continue;
    s.x[i] += amount * (rng.uniform() - 0.5);
    s.y[i] += amount * (rng.uniform() - 0.5);
  }
}

TEST(NeighborList, EqualsBruteForceOnRandomPeriodicConfigurations) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    ParticleSystem system = testing::random_disks(500, 0.85, seed);
    NeighborList list;
    list.build(system);
    Rng rng(seed + 100);
    for (int round = 0; round < 30; ++round) {
      jiggle(system, rng, 0.12);
      list.update(system);
      bool duplicate;
      EXPECT_EQ(listed_contacts(system, list, duplicate), brute_force_contacts(system))
          << "seed " << seed << " round " << round;
      EXPECT_FALSE(duplicate);
    }
    EXPECT_GT(list.builds(), 2u);
  }
}

TEST(NeighborList, FindsPairsAcrossThePeriodicBoundaryInBothDirections) {
  ParticleSystem system = testing::random_disks(200, 0.8, 42);
  // Put a pair straddling each edge and the corner.
  system.x[0] = 0.1;
  system.y[0] = 0.1;
  system.x[1] = system.box_x - 0.3;
  system.y[1] = system.box_y - 0.4;
  NeighborList list;
  list.build(system);
  bool duplicate;
  const PairSet contacts = listed_contacts(system, list, duplicate);
  EXPECT_TRUE(contacts.count({0, 1}));
  EXPECT_EQ(contacts, brute_force_contacts(system));
}

// Walls: y not periodic, a top slab sliding in x as under shear, no wall-wall pairs.
TEST(NeighborList, EqualsBruteForceWithMovingWalls) {
  ParticleSystem system = testing::random_disks(600, 0.85, 9);
  system.periodic_y = false;
  for (std::size_t i = 0; i < system.size(); ++i) {
    if (system.y[i] < 2.5) system.role[i] = ParticleRole::BottomWall;
    if (system.y[i] > system.box_y - 2.5) system.role[i] = ParticleRole::TopWall;
  }
  NeighborList list;
  list.build(system);
  Rng rng(3);
  for (int round = 0; round < 60; ++round) {
    jiggle(system, rng, 0.1);
    for (std::size_t i = 0; i < system.size(); ++i) {
      if (system.role[i] == ParticleRole::TopWall) {
        system.x[i] += 0.07;                    // shear
        system.y[i] += 0.05 * std::sin(round);  // vibration
      }
    }
    list.update(system);
    bool duplicate;
    const PairSet listed = listed_contacts(system, list, duplicate);
    EXPECT_EQ(listed, brute_force_contacts(system)) << "round " << round;
    EXPECT_FALSE(duplicate);
    for (std::size_t p = 0; p < list.pair_count(); ++p) {
      EXPECT_FALSE(system.is_wall(list.first[p]) && system.is_wall(list.second[p]));
    }
  }
  EXPECT_GT(list.builds(), 5u);
}

// The skin of a large time step (NeighborList::skin_for) lists every touching pair too.
TEST(NeighborList, EqualsBruteForceWithTheSkinOfTheLargestDt) {
  EXPECT_EQ(NeighborList::skin_for(0.01), NeighborList::kDefaultSkin);
  EXPECT_EQ(NeighborList::skin_for(0.05), NeighborList::kDefaultSkin);
  EXPECT_DOUBLE_EQ(NeighborList::skin_for(kMaxDt), 0.6);
  ParticleSystem system = testing::random_disks(600, 0.85, 11);
  system.periodic_y = false;
  for (std::size_t i = 0; i < system.size(); ++i) {
    if (system.y[i] < 2.5) system.role[i] = ParticleRole::BottomWall;
    if (system.y[i] > system.box_y - 2.5) system.role[i] = ParticleRole::TopWall;
  }
  NeighborList list(NeighborList::skin_for(kMaxDt));
  list.build(system);
  Rng rng(5);
  for (int round = 0; round < 60; ++round) {
    jiggle(system, rng, 0.15);
    for (std::size_t i = 0; i < system.size(); ++i) {
      if (system.role[i] == ParticleRole::TopWall) system.x[i] += 0.1;
    }
    list.update(system);
    bool duplicate;
    EXPECT_EQ(listed_contacts(system, list, duplicate), brute_force_contacts(system))
        << "round " << round;
    EXPECT_FALSE(duplicate);
  }
  EXPECT_GT(list.builds(), 3u);
}

// A common drift (the top wall sliding with the bulk that follows it) is no reason to
// rebuild; one particle moving by more than the skin relative to its neighbours is.
TEST(NeighborList, RebuildsForRelativeDisplacementsNotForACommonDrift) {
  ParticleSystem system = testing::random_disks(600, 0.85, 11);
  system.periodic_y = false;
  for (std::size_t i = 0; i < system.size(); ++i) {
    if (system.y[i] > system.box_y - 2.5) system.role[i] = ParticleRole::TopWall;
  }
  NeighborList list;
  list.build(system);
  const double drift = 4.0 * list.skin();
  for (std::size_t i = 0; i < system.size(); ++i) system.x[i] += drift;
  EXPECT_FALSE(list.needs_rebuild(system));
  system.x[7] += 1.01 * list.skin();
  EXPECT_TRUE(list.needs_rebuild(system));
}

TEST(NeighborList, RebuildFromSavedReferenceGivesTheSameList) {
  ParticleSystem system = testing::random_disks(300, 0.85, 4);
  NeighborList list;
  list.build(system);
  Rng rng(8);
  jiggle(system, rng, 0.1);
  NeighborList restored;
  restored.build_from_reference(system, list.x_reference(), list.y_reference());
  EXPECT_EQ(restored.first, list.first);
  EXPECT_EQ(restored.second, list.second);
  EXPECT_EQ(restored.shift_x, list.shift_x);
}

}  // namespace
}  // namespace shearflow
