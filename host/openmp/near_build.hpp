#pragma once
// The near list's build and put-back (kernels/near_list.hpp) on a team of
// threads: one range of particles per thread, the phases of a build
// separated by barriers.
#include <omp.h>

#include <algorithm>
#include <cstdint>

#include "block_split.hpp"
#include "../../kernels/near_list.hpp"
#include "../../kernels/parallel.hpp"

namespace mixstress {

// The particles whose rows thread t of `team` builds: those of its range of
// blocks in `split` (the kick + drift's, so it finds their positions in its
// own cache), or an even share. The lists do not depend on it.
inline void near_particle_range(const BlockSplit* split, int t, int team, std::int64_t n, std::int64_t& i0, std::int64_t& i1) {
  if (!split) {
    i0 = n * t / team;
    i1 = n * (t + 1) / team;
    return;
  }
  std::int64_t first, last;  // an even split of the blocks if the ranges are not for this team
  split->range(t, team, pair_block_count(n), first, last);
  i0 = std::min(n, first * kPairBlock);
  i1 = std::min(n, last * kPairBlock);
}

// mark(t, i0, i1): phase (a) of thread t (NearList::mark_rows or mark_rows_by).
template <class T, class Mark>
void build_near_list_marked(NearList<T>& near, const NeighborList& nl, const ParticleStore<T>& store, PairBuffers<T>& buffers,
                            const BlockSplit* split, Mark&& mark) {
  const std::int64_t n = static_cast<std::int64_t>(store.size());
  const bool parallel = n >= kParallelMinParticles;
  near.start_build(nl, n, parallel ? omp_get_max_threads() : 1, buffers);
  std::int64_t reach = 0;
#pragma omp parallel if (parallel) reduction(max : reach)
  {
    const int t = omp_get_thread_num(), team = omp_get_num_threads();
    std::int64_t i0, i1;
    near_particle_range(split, t, team, n, i0, i1);
    mark(t, i0, i1);
#pragma omp barrier
    near.count_kept_lower(nl, t, i0, i1);
#pragma omp single
    near.size_arrays(buffers);
    reach = std::max(reach, near.place_rows_of(nl, store, t, team, i0, i1));
#pragma omp barrier
    near.copy_entry_state(nl, buffers, t);
  }
  near.finish_build(reach);
}

template <class T>
void build_near_list(NearList<T>& near, const NeighborList& nl, const ParticleStore<T>& store, T shell, PairBuffers<T>& buffers,
                     const BlockSplit* split = nullptr) {
  build_near_list_marked(near, nl, store, buffers, split,
                         [&](int t, std::int64_t i0, std::int64_t i1) { near.mark_rows(nl, store, shell, buffers, t, i0, i1); });
}

// The near entries' history and touching flags back into the neighbour
// list's entries, by the build's ranges, so each thread writes the entries
// its build then reads.
template <class T>
void put_back_near(const NearList<T>& near, PairBuffers<T>& buffers, const BlockSplit* split = nullptr) {
  if (!near.current) return;  // never built, or the neighbour list has changed since
  const std::int64_t n = static_cast<std::int64_t>(near.upper_offset.size()) - 1;
#pragma omp parallel if (n >= kParallelMinParticles)
  {
    std::int64_t i0, i1;
    near_particle_range(split, omp_get_thread_num(), omp_get_num_threads(), n, i0, i1);
    near.put_back_rows(buffers, i0, i1);
  }
}

}  // namespace mixstress
