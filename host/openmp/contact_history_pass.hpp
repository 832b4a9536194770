#pragma once
// The contact history's stash and restore (kernels/contact_history.hpp) run
// over the particles in even static ranges, one per thread; each range
// writes only its own particles' slots or entries.
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "../../kernels/contact_history.hpp"
#include "../../kernels/pair_buffers.hpp"
#include "../../kernels/parallel.hpp"

namespace mixstress {

// Pair entries -> per-particle slots. Returns the smallest slot index of a
// particle whose points did not fit, or -1.
template <class T>
std::int64_t stash_history(const NeighborList& nl, const PairBuffers<T>& buffers, const std::vector<std::int32_t>& id,
                           ContactHistory<T>& h) {
  const std::int64_t n = static_cast<std::int64_t>(h.count.size());
  std::int64_t overflow = n;
  with_points(buffers.points, [&](auto K) {
#pragma omp parallel if (n >= kParallelMinParticles) reduction(min : overflow)
    {
      const std::int64_t t = omp_get_thread_num(), team = omp_get_num_threads();
      const std::int64_t i0 = n * t / team, i1 = n * (t + 1) / team;
      const std::int64_t bad =
          stash_history_rows<K()>(nl, buffers.tangential.data(), K() == 2 ? buffers.touching.data() : nullptr, id.data(), h, i0, i1);
      if (bad < i1) overflow = std::min(overflow, bad);
    }
  });
  return overflow < n ? overflow : -1;
}

// Per-particle slots -> the entries of a freshly built list.
template <class T>
void restore_history(const NeighborList& nl, const std::vector<std::int32_t>& id, const ContactHistory<T>& h, PairBuffers<T>& buffers) {
  const std::int64_t n = static_cast<std::int64_t>(h.count.size());
  const std::size_t m = nl.upper.size() * std::size_t(buffers.points);
  buffers.tangential.resize(m);
  buffers.touching.resize(m);
  with_points(buffers.points, [&](auto K) {
#pragma omp parallel if (n >= kParallelMinParticles)
    {
      const std::int64_t t = omp_get_thread_num(), team = omp_get_num_threads();
      restore_history_rows<K()>(nl, id.data(), h, buffers.tangential.data(), buffers.touching.data(), n * t / team, n * (t + 1) / team);
    }
  });
}

}  // namespace mixstress
