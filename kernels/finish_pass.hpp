#pragma once
// The second pass of a step, per block, fused so the particle arrays are
// streamed once: add the partners' shares of the pair forces (gather), add
// the wall contacts, then the closing half kick of velocity Verlet and,
// when the caller steps on at once, the next step's opening kick and drift
// (FinishEnd::kick_drift: the particles are then half a step ahead of
// `time_s` until the next step, see Simulation::step). The
// wall loads are kept per fixed block of particles (reduced by
// force_pass.hpp), so they do not depend on the thread count or on the
// split of the blocks between threads.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "cycle_clock.hpp"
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
  WallLoad<T>* block_loads;          // blocks x pieces
  std::int64_t n;
  T dt;
  Vec3<T> gravity;
  Vec3<T> lo, hi;                    // m, the domain (FinishEnd::kick_drift's check)
  FinishPhaseTicks* phase_ticks;     // per thread, or null: the phases not timed
};

// The finish pass on block b, once the pair pass has run every block that
// holds an owner of b's partner slots (and b itself): the partners' shares
// added, the wall contacts, and the end `End`. Its wall loads go to
// block_loads[b]; the drift's sums (FinishEnd::kick_drift) are added to
// `drift`. The drift moves only block b's particles, which no block still
// in its pair pass reads (the caller waits for the pair pass within the
// near list's reach of b, force_pass.hpp).
template <class Model, FinishEnd End, class T>
MIXSTRESS_INLINE void finish_block(const FinishPassArgs<T, Model>& a, std::int64_t b, int thread, DriftSums& drift) {
  const ParticleView<T> p = a.p;
  const PairView<T> buf = a.buf;
  const std::int32_t* __restrict lower_offset = a.lower_offset;
  const std::int32_t* __restrict lower_owner = a.lower_owner;
  const int pieces = a.walls->pieces;
  // Each block zeroes its own loads (zeroed by the master, the other
  // thread's blocks cost a cross-core transfer per line: 6 us of a 2-thread
  // step on this VM, where a barrier takes 1.6 us).
  WallLoad<T>* bl = a.block_loads + std::size_t(b) * pieces;
  std::fill(bl, bl + pieces, WallLoad<T>{});
  const std::int64_t first = b * kPairBlock, last = std::min(a.n, first + kPairBlock);
  // The partners' shares of the block: its touching partner slots listed
  // (in order, in rounds), then added as one flat loop (a loop per
  // particle would mispredict its exit at nearly every particle). Two
  // thirds of the near slots do not touch; their shares are not read.
  // Added in place to the block's force and torque (the pair pass's sums).
  Vec3<T>* __restrict acc_f = p.force + first;
  Vec3<T>* __restrict acc_t = p.torque + first;
  FinishPhaseTicks* const ticks = a.phase_ticks ? a.phase_ticks + thread : nullptr;
  const std::uint64_t c0 = ticks ? clock_ticks() : 0;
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
  const std::uint64_t c1 = ticks ? clock_ticks() : 0;
  if (pieces > 0) walls_on_block<Model>(p, first, last, *a.walls, *a.table, a.dt, a.walls->lanes[thread].lanes(), acc_f, acc_t, bl);
  const std::uint64_t c2 = ticks ? clock_ticks() : 0;
  if constexpr (End == FinishEnd::kick) closing_kick(p, first, last, T(0.5) * a.dt, a.gravity);
  if constexpr (End == FinishEnd::kick_drift) {
    const DriftSums s = closing_kick_drift_range(p, first, last, a.dt, a.gravity, a.lo, a.hi);
    drift.outside += s.outside;
    drift.speed2 = std::max(drift.speed2, s.speed2);
  }
  if (ticks) {
    const std::uint64_t c3 = clock_ticks();
    ticks->gather += c1 - c0;
    ticks->walls += c2 - c1;
    ticks->end += c3 - c2;
  }
}

}  // namespace mixstress
