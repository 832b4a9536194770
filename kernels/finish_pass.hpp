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
#include "simd.hpp"
#include "wall_forces.hpp"

namespace mixstress {

// Partner slots listed at a time by the gather (a block has ~140).
inline constexpr std::int32_t kGatherRound = 512;

// The closing half kick of the particles [first, last), whose force and
// torque are complete.
template <class T>
MIXSTRESS_INLINE void closing_kick(const ParticleView<T>& p, std::int64_t first, std::int64_t last, T h, Vec3<T> gravity) {
#ifdef MIXSTRESS_AVX512
  if constexpr (std::is_same_v<T, double>) {
    const GroupKick kick(h, gravity);
    for (std::int64_t i = first; i < last; i += 8) {
      const GroupMasks k = group_masks(last - i < 8 ? last - i : 8);
      __m512d v[3];
      kick.apply(k, &p.velocity[i].x, &p.angular_velocity[i].x, &p.force[i].x, &p.torque[i].x, p.inv_mass + i, p.inv_inertia + i, v);
    }
    return;
  }
#endif
  for (std::int64_t i = first; i < last; ++i) kick_one(p, i, h, gravity, p.force[i], p.torque[i]);
}

// Kick = false: forces only (the initial evaluation of a run).
template <class Model, bool Kick, class T>
void finish_forces(ParticleStore<T>& store, const NearList<T>& near, PairBuffers<T>& buffers, const WallPass<T>& walls,
                   const PairTable<T>& table, T dt, Vec3<T> gravity, std::vector<WallLoad<T>>& block_loads, WallLoad<T>* load,
                   BlockSplit& split) {
  const std::int64_t n = static_cast<std::int64_t>(store.size());
  const ParticleView<T> p = view(store);
  const PairView<T> buf = view(buffers);
  const std::int32_t* __restrict lower_offset = near.lower_offset.data();
  const std::int32_t* __restrict lower_owner = near.lower_owner.data();
  const std::int64_t blocks = pair_block_count(n);
  const int pieces = walls.pieces;
  // Each block zeroes its own loads (zeroed here by the master, the other
  // thread's blocks cost a cross-core transfer per line: 6 us of a 2-thread
  // step on this VM, where a barrier takes 1.6 us).
  block_loads.resize(std::size_t(blocks) * pieces);
  const T h = T(0.5) * dt;
  split.start(blocks);
#pragma omp parallel if (n >= kParallelMinParticles)
  {
    split.run(omp_get_thread_num(), omp_get_num_threads(), blocks, [&](std::int64_t b) {
      WallLoad<T>* bl = block_loads.data() + std::size_t(b) * pieces;
      std::fill(bl, bl + pieces, WallLoad<T>{});
      const std::int64_t first = b * kPairBlock, last = std::min(n, first + kPairBlock);
      // The partners' shares of the block: its touching partner slots
      // listed (in order, in rounds), then added as one flat loop (a loop
      // per particle would mispredict its exit at nearly every particle).
      // Two thirds of the near slots do not touch; their shares are not read.
      // Added in place to the block's force and torque (the pair pass's sums).
      Vec3<T>* __restrict acc_f = p.force + first;
      Vec3<T>* __restrict acc_t = p.torque + first;
      const std::int32_t k_end = lower_offset[last];
      for (std::int32_t k_first = lower_offset[first]; k_first < k_end; k_first += kGatherRound) {
        std::int32_t listed[kGatherRound + 16];
        const std::int64_t count = list_set_flags(buf.share_touching, k_first, std::min(k_end, k_first + kGatherRound), listed);
        for (std::int64_t c = 0; c < count; ++c) {
          const std::int32_t k = listed[c];
          const std::int64_t q = lower_owner[k] - first;
          acc_f[q] += buf.force_j[k];
          acc_t[q] += buf.torque_j[k];
        }
      }
      if (pieces > 0)
        walls_on_block<Model>(p, first, last, walls, table, dt, walls.lanes[omp_get_thread_num()].lanes(), acc_f, acc_t, bl);
      if constexpr (Kick) closing_kick(p, first, last, h, gravity);
    });
  }
  // Each piece's load summed over the blocks in block order, reading the
  // blocks' loads once, in memory order.
  for (int k = 0; k < pieces; ++k) load[k] = WallLoad<T>{};
  for (std::int64_t b = 0; b < blocks; ++b)
    for (int k = 0; k < pieces; ++k) load[k] += block_loads[std::size_t(b) * pieces + k];
}

}  // namespace mixstress
