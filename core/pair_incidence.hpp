#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace shearflow {

// The pairs of a half list seen from each particle: for particle i, the pairs in which
// it takes part, in list order, each as a slot: 4p when i is pair p's first (it gets
// +F_p), 4p + 2 when it is its second (-F_p), the offsets of (F_p,x, F_p,y) and its
// negative in an array of four doubles per pair. The SIMD force loop writes every
// pair's force and its negative there and then sums each particle's slots in list
// order: the same additions, in the same order, as adding +F_p and -F_p to the two
// particles pair by pair, but without a store-to-load chain through a particle that
// several consecutive pairs share. The particles are taken in blocks of kBlock in a
// given order (the cell list's, so that a block's slots lie close together in the
// array, which at L_y = 290.8 is larger than the L2 cache) and grouped within each
// block by their number of pairs, so that the sum over a particle's slots runs a loop
// of one trip count per group.
struct PairIncidence {
  static constexpr std::size_t kBlock = 128;

  // Group g: particles members[group_begin[g] .. group_begin[g + 1]), each with
  // group_pairs[g] slots, stored one particle after the other in slots.
  std::vector<std::int32_t> group_pairs, group_begin;
  std::vector<std::int32_t> members;
  std::vector<std::int32_t> slots;

  // From the list's pair arrays (first[p] != second[p]) over the particles of `order`,
  // each once.
  void build(const std::vector<std::int32_t>& first, const std::vector<std::int32_t>& second,
             const std::vector<std::int32_t>& order);
};

}  // namespace shearflow
