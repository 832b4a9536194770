#pragma once
// The opening kick and drift of a step (kernels/integrate.hpp) on OpenMP
// threads, in blocks of kPairBlock particles over the threads' ranges of
// `split` (those the finish pass before ran, so each thread finds its
// particles in its own cache; an even split if they are not for today's
// blocks and team; see block_split.hpp). Results do not depend on the
// split: per-particle updates, an integer sum and maxima.
#include <omp.h>

#include <algorithm>
#include <cstdint>

#include "../../kernels/integrate.hpp"
#include "../../kernels/parallel.hpp"
#include "block_split.hpp"

namespace mixstress {

template <class T>
DriftStatus kick_drift(ParticleStore<T>& store, T dt, Vec3<T> gravity, Vec3<T> lo, Vec3<T> hi, BlockSplit& split) {
  const std::int64_t n = static_cast<std::int64_t>(store.size());
  const ParticleView<T> p = view(store);
  // Blocks are whole groups of 8 particles, so that only the last group of
  // all is partial, whatever the thread count.
  static_assert(kPairBlock % 8 == 0);
  const std::int64_t blocks = pair_block_count(n);
  std::int64_t outside = 0;
  double speed2 = 0;
  split.start(blocks);
#pragma omp parallel if (n >= kParallelMinParticles) reduction(+ : outside) reduction(max : speed2)
  {
    split.run(omp_get_thread_num(), omp_get_num_threads(), blocks, [&](std::int64_t b) {
      const DriftSums s = kick_drift_range(p, b * kPairBlock, std::min(n, (b + 1) * kPairBlock), dt, gravity, lo, hi);
      outside += s.outside;
      speed2 = std::max(speed2, s.speed2);
    });
  }
  return drift_status(store, {outside, speed2}, lo, hi);
}

}  // namespace mixstress
