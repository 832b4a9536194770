#pragma once
// The second pass of a step, per block, fused so the particle arrays are
// streamed once: add the partners' shares of the pair forces (gather), add
// the wall contacts, then the closing half kick of velocity Verlet and,
// when the caller steps on at once, the next step's opening kick and drift
// (FinishEnd::kick_drift: the particles are then half a step ahead of
// `time_s` until the next step, see Simulation::step). The
// wall loads are kept per fixed block of particles (reduced by
// host/openmp/force_pass.hpp), so they do not depend on the thread count or on the
// split of the blocks between threads.
#include <algorithm>
#include <cstdint>
#include <vector>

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

// How the finish pass ends a block: forces only (the initial evaluation of
// a run), the closing half kick, or the closing kick and the next step's
// opening kick and drift with its checks (closing_kick_drift_range, the same
// arithmetic as the separate pass: the same bits).
enum class FinishEnd { forces, kick, kick_drift };

// What every block of the finish pass reads.
template <class T, class Model>
struct FinishPassArgs {
  ParticleView<T> p;
  PairView<T> buf;
  const std::int32_t* lower_offset;  // per particle + 1: its near partner slots
  const std::int32_t* lower_owner;   // per partner slot: the particle whose row holds it (the share's receiver)
  const WallPass<T>* walls;
  const PairTable<T, Model>* table;
  WallLoad<T>* block_loads;  // blocks x pieces
  std::int64_t n;
  ContactClock<T> clock;  // the kicks are by clock.step_s
  Vec3<T> gravity;
  Vec3<T> lo, hi;  // m, the domain (FinishEnd::kick_drift's check)
};

// The finish pass on block b, once the pair pass has run every block that
// holds an owner of b's partner slots (and b itself), in three phases that
// the execution layer runs in order on one thread (and may time apart):
// the partners' shares added (finish_gather), the wall contacts
// (finish_walls), and the end `End` (finish_end). Its wall loads go to
// block_loads[b]; the drift's sums (FinishEnd::kick_drift) are added to
// `drift`. The drift moves only block b's particles, which no block still
// in its pair pass reads (the caller waits for the pair pass within the
// near list's reach of b, host/openmp/force_pass.hpp).

// The partners' shares of the block: its touching partner slots listed (in
// order, in rounds), then added as one flat loop (a loop per particle would
// mispredict its exit at nearly every particle). Two thirds of the near
// slots do not touch; their shares are not read. Added in place to the
// block's force and torque (the pair pass's sums).
template <class T, class Model>
MIXSTRESS_INLINE void finish_gather(const FinishPassArgs<T, Model>& a, std::int64_t b) {
  const ParticleView<T> p = a.p;
  const PairView<T> buf = a.buf;
  const std::int32_t* __restrict lower_offset = a.lower_offset;
  const std::int32_t* __restrict lower_owner = a.lower_owner;
  const std::int64_t first = b * kPairBlock, last = std::min(a.n, first + kPairBlock);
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
}

// The block's wall contacts, with the thread's wall lanes; its loads into
// block_loads[b] (each block zeroes its own: zeroed by the master, the
// other thread's blocks cost a cross-core transfer per line, 6 us of a
// 2-thread step on this VM, where a barrier takes 1.6 us).
template <class Model, class T>
MIXSTRESS_INLINE void finish_walls(const FinishPassArgs<T, Model>& a, std::int64_t b, const WallLanes<T>& lanes) {
  const int pieces = a.walls->pieces;
  WallLoad<T>* bl = a.block_loads + std::size_t(b) * pieces;
  std::fill(bl, bl + pieces, WallLoad<T>{});
  if (pieces == 0) return;
  const std::int64_t first = b * kPairBlock, last = std::min(a.n, first + kPairBlock);
  walls_on_block<Model>(a.p, first, last, *a.walls, *a.table, a.clock, lanes, a.p.force + first, a.p.torque + first, bl);
}

template <FinishEnd End, class T, class Model>
MIXSTRESS_INLINE void finish_end(const FinishPassArgs<T, Model>& a, std::int64_t b, DriftSums& drift) {
  const std::int64_t first = b * kPairBlock, last = std::min(a.n, first + kPairBlock);
  if constexpr (End == FinishEnd::kick) closing_kick(a.p, first, last, T(0.5) * a.clock.step_s, a.gravity);
  if constexpr (End == FinishEnd::kick_drift) {
    const DriftSums s = closing_kick_drift_range(a.p, first, last, a.clock.step_s, a.gravity, a.lo, a.hi);
    drift.outside += s.outside;
    drift.speed2 = std::max(drift.speed2, s.speed2);
  }
}

}  // namespace mixstress
