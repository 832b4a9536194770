#pragma once
// The second pass of a step, fused so the particle arrays are streamed once:
// add the partners' shares of the pair forces (gather), add the wall contacts,
// then the closing half kick of velocity Verlet. The wall loads are reduced
// per fixed block of particles, so they do not depend on the thread count
// or on the split of the blocks between threads.
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "block_split.hpp"
#include "integrate.hpp"
#include "near_list.hpp"
#include "pair_buffers.hpp"
#include "pair_forces.hpp"
#include "parallel.hpp"
#include "wall_forces.hpp"

namespace mixstress {

// Kick = false: forces only (the initial evaluation of a run).
template <class Model, bool Kick, class T>
void finish_forces(ParticleStore<T>& store, const NearList<T>& near, PairBuffers<T>& buffers, const WallPass<T>& walls,
                   const PairTable<T>& table, T dt, Vec3<T> gravity, std::vector<WallLoad<T>>& block_loads, WallLoad<T>* load,
                   const BlockSplit& split) {
  const std::int64_t n = static_cast<std::int64_t>(store.size());
  const ParticleView<T> p = view(store);
  const PairView<T> buf = view(buffers);
  const std::int32_t* __restrict lower_offset = near.lower_offset.data();
  const std::int32_t* __restrict lower_owner = near.lower_owner.data();
  const std::int64_t blocks = pair_block_count(n);
  const int pieces = walls.pieces;
  block_loads.assign(std::size_t(blocks) * pieces, WallLoad<T>{});
  const T h = T(0.5) * dt;
#pragma omp parallel if (n >= kParallelMinParticles)
  {
    std::int64_t b_first, b_last;
    split.range(omp_get_thread_num(), omp_get_num_threads(), blocks, b_first, b_last);
    for (std::int64_t b = b_first; b < b_last; ++b) {
      WallLoad<T>* bl = block_loads.data() + std::size_t(b) * pieces;
      const std::int64_t first = b * kPairBlock, last = std::min(n, first + kPairBlock);
      // The partners' shares of the block, as one flat loop over its near
      // partner slots in order (a stream: shares are stored so; a loop per
      // particle would mispredict its exit at nearly every particle).
      // Non-touching slots hold exact zeros.
      Vec3<T> acc_f[kPairBlock], acc_t[kPairBlock];
      for (std::int64_t i = first; i < last; ++i) {
        acc_f[i - first] = p.force[i];
        acc_t[i - first] = p.torque[i];
      }
      const std::int32_t k_end = lower_offset[last];
      for (std::int32_t k = lower_offset[first]; k < k_end; ++k) {
        const std::int64_t q = lower_owner[k] - first;
        acc_f[q] += buf.force_j[k];
        acc_t[q] += buf.torque_j[k];
      }
      for (std::int64_t i = first; i < last; ++i) {
        // The sums live in locals whose address nothing takes, so they stay
        // in registers; the wall code (which takes its sums by reference)
        // gets copies, and only for the few particles near a wall.
        Vec3<T> f = acc_f[i - first], t = acc_t[i - first];
        if (pieces > 0) {
          if (walls.near[i] != 0) {
            Vec3<T> fw = f, tw = t;
            walls_on_particle<Model>(p, i, walls, table, dt, fw, tw, bl);
            f = fw;
            t = tw;
          } else {
            walls.touching[i] = 0;
          }
        }
        p.force[i] = f;
        p.torque[i] = t;
        if constexpr (Kick) kick_one(p, i, h, gravity, f, t);
      }
    }
  }
  for (int k = 0; k < pieces; ++k) {
    WallLoad<T> total;
    for (std::int64_t b = 0; b < blocks; ++b) total += block_loads[std::size_t(b) * pieces + k];
    load[k] = total;
  }
}

}  // namespace mixstress
