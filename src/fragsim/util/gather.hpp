// Reordering and subsetting the parallel arrays of a store (particles, beams) by slot index.
#pragma once

#include <cstddef>
#include <vector>

namespace fragsim {

/// Replaces `a` by a[slots[0]], a[slots[1]], ...: a permutation (reorder) or the kept subset
/// (select), in the order of `slots`.
template <class T>
void gather(std::vector<T>& a, const std::vector<std::size_t>& slots) {
  std::vector<T> out;
  out.reserve(slots.size());
  for (std::size_t k : slots) out.push_back(a[k]);
  a.swap(out);
}

}  // namespace fragsim
