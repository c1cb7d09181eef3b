#include "pair_incidence.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "test_systems.hpp"

namespace shearflow {
namespace {

// Each particle's slots as they come out of the incidence, keyed by particle.
std::vector<std::vector<std::int32_t>> slots_by_particle(const PairIncidence& incidence,
                                                         std::size_t n) {
  std::vector<std::vector<std::int32_t>> by_particle(n);
  std::size_t next = 0;
  for (std::size_t g = 0; g < incidence.group_pairs.size(); ++g) {
    for (int m = incidence.group_begin[g]; m < incidence.group_begin[g + 1]; ++m) {
      for (int k = 0; k < incidence.group_pairs[g]; ++k) {
        by_particle[incidence.members[m]].push_back(incidence.slots[next++]);
      }
    }
  }
  EXPECT_EQ(next, incidence.slots.size());
  return by_particle;
}

TEST(PairIncidence, ListsEachParticlesPairsInListOrderWithTheirSign) {
  // Pairs 0: (0, 1), 1: (2, 0), 2: (1, 2), 3: (0, 3); particle 4 has none.
  PairIncidence incidence;
  incidence.build({0, 2, 1, 0}, {1, 0, 2, 3}, {0, 1, 2, 3, 4});
  const auto slots = slots_by_particle(incidence, 5);
  EXPECT_EQ(slots[0],
            (std::vector<std::int32_t>{0, 6, 12}));  // first of 0, second of 1, first of 3
  EXPECT_EQ(slots[1], (std::vector<std::int32_t>{2, 8}));
  EXPECT_EQ(slots[2], (std::vector<std::int32_t>{4, 10}));
  EXPECT_EQ(slots[3], (std::vector<std::int32_t>{14}));
  EXPECT_TRUE(slots[4].empty());
  // Groups by count, ascending: {4}, {3}, {1, 2}, {0}.
  EXPECT_EQ(incidence.group_pairs, (std::vector<std::int32_t>{0, 1, 2, 3}));
  EXPECT_EQ(incidence.members, (std::vector<std::int32_t>{4, 3, 1, 2, 0}));
}

TEST(PairIncidence, NeighborListSeesEveryPairOnceFromEachOfItsParticles) {
  ParticleSystem system = testing::random_disks(400, 0.85, 3);
  NeighborList list;
  list.build(system);
  const auto slots = slots_by_particle(list.incidence, system.size());
  std::vector<int> seen(2 * list.pair_count(), 0);
  for (std::size_t i = 0; i < system.size(); ++i) {
    for (std::size_t k = 0; k < slots[i].size(); ++k) {
      const std::int32_t slot = slots[i][k];
      const std::size_t p = static_cast<std::size_t>(slot / 4);
      const bool second = slot % 4 == 2;
      EXPECT_EQ(second ? list.second[p] : list.first[p], static_cast<std::int32_t>(i));
      if (k > 0) {
        EXPECT_LT(slots[i][k - 1], slot);  // list order
      }
      ++seen[slot / 2];
    }
  }
  for (int count : seen) EXPECT_EQ(count, 1);
}

}  // namespace
}  // namespace shearflow
