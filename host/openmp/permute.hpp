#pragma once
// The sort's permutation of per-particle arrays (the store's fields, the
// history rows, the walls' rows), in a static schedule: each slot is
// written once.
#include <cstdint>
#include <vector>

#include "../../kernels/parallel.hpp"

namespace mixstress {

// Gathers v[k] = v_old[order[k]] through a scratch vector that is kept between
// calls (no allocation once it has grown to size).
template <class X>
void permute_gather(std::vector<X>& v, const std::vector<std::int32_t>& order, std::vector<X>& scratch) {
  const std::int64_t n = static_cast<std::int64_t>(v.size());
  if (scratch.size() != v.size()) scratch.resize(v.size());
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t k = 0; k < n; ++k) scratch[k] = v[order[k]];
  v.swap(scratch);
}

// Same for arrays of `width` consecutive entries per particle (history
// slots), of which only the first used(old index) of each row are moved:
// the rest of a row holds nothing that is read (the contact history
// stores ~1 of 16 slots, a wall history row matters only while the
// particle touches a piece), and moving whole rows made the permutation
// the largest part of a rebuild (4 of 15 M cycles, docs/performance.md).
template <class X, class Used>
void permute_gather_rows(std::vector<X>& v, std::size_t width, const std::vector<std::int32_t>& order, std::vector<X>& scratch, Used used) {
  const std::int64_t n = static_cast<std::int64_t>(order.size());
  if (scratch.size() != v.size()) scratch.resize(v.size());
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t k = 0; k < n; ++k) {
    const std::size_t src = static_cast<std::size_t>(order[k]) * width, dst = static_cast<std::size_t>(k) * width;
    const std::size_t m = static_cast<std::size_t>(used(order[k]));
    for (std::size_t s = 0; s < m; ++s) scratch[dst + s] = v[src + s];
  }
  v.swap(scratch);
}

}  // namespace mixstress
