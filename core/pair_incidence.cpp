#include "pair_incidence.hpp"

#include <algorithm>

namespace shearflow {

void PairIncidence::build(const std::vector<std::int32_t>& first,
                          const std::vector<std::int32_t>& second,
                          const std::vector<std::int32_t>& order) {
  const std::size_t n = order.size();
  const std::size_t pairs = first.size();
  std::vector<std::int32_t> count(n, 0);
  for (std::size_t p = 0; p < pairs; ++p) {
    ++count[first[p]];
    ++count[second[p]];
  }
  const std::int32_t most = n == 0 ? 0 : *std::max_element(count.begin(), count.end());
  // Block by block of `order`, the particles by their number of pairs (stable).
  members.resize(n);
  group_pairs.clear();
  group_begin.clear();
  std::vector<std::int32_t> per_count(static_cast<std::size_t>(most) + 2);
  for (std::size_t block = 0; block < n; block += kBlock) {
    const std::size_t block_end = std::min(n, block + kBlock);
    std::fill(per_count.begin(), per_count.end(), 0);
    for (std::size_t k = block; k < block_end; ++k) ++per_count[count[order[k]] + 1];
    for (std::int32_t c = 0; c <= most; ++c) per_count[c + 1] += per_count[c];
    for (std::int32_t c = 0; c <= most; ++c) {
      if (per_count[c + 1] == per_count[c]) continue;
      group_pairs.push_back(c);
      group_begin.push_back(static_cast<std::int32_t>(block) + per_count[c]);
    }
    for (std::size_t k = block; k < block_end; ++k) {
      const std::int32_t i = order[k];
      members[block + static_cast<std::size_t>(per_count[count[i]]++)] = i;
    }
  }
  group_begin.push_back(static_cast<std::int32_t>(n));
  // Each particle's first slot, in the order of members; then the slots in list order.
  std::vector<std::int32_t> fill(n);
  std::int32_t start = 0;
  for (std::size_t m = 0; m < n; ++m) {
    fill[members[m]] = start;
    start += count[members[m]];
  }
  slots.resize(2 * pairs);
  for (std::size_t p = 0; p < pairs; ++p) {
    const auto offset = static_cast<std::int32_t>(4 * p);
    slots[fill[first[p]]++] = offset;
    slots[fill[second[p]]++] = offset + 2;
  }
}

}  // namespace shearflow
