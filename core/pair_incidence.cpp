#include "pair_incidence.hpp"

#include <algorithm>

namespace shearflow {

void PairIncidence::build(const std::vector<std::int32_t>& first,
                          const std::vector<std::int32_t>& second, std::size_t n) {
  const std::size_t pairs = first.size();
  std::vector<std::int32_t> count(n, 0);
  for (std::size_t p = 0; p < pairs; ++p) {
    ++count[first[p]];
    ++count[second[p]];
  }
  const std::int32_t most = n == 0 ? 0 : *std::max_element(count.begin(), count.end());
  // Particles by their number of pairs (stable: ascending index within a group).
  std::vector<std::int32_t> per_count(static_cast<std::size_t>(most) + 2, 0);
  for (std::size_t i = 0; i < n; ++i) ++per_count[count[i] + 1];
  for (std::int32_t c = 0; c <= most; ++c) per_count[c + 1] += per_count[c];
  members.resize(n);
  std::vector<std::int32_t> next(per_count.begin(), per_count.end() - 1);
  for (std::size_t i = 0; i < n; ++i) members[next[count[i]]++] = static_cast<std::int32_t>(i);
  group_pairs.clear();
  group_begin.clear();
  for (std::int32_t c = 0; c <= most; ++c) {
    if (per_count[c + 1] == per_count[c]) continue;
    group_pairs.push_back(c);
    group_begin.push_back(per_count[c]);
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
