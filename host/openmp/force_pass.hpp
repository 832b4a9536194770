#pragma once
// The execution layer of a step's forces on OpenMP threads (what a GPU or
// MPI backend would replace; the kernels it runs are pure functions of
// views, kernels/pair_forces.hpp and kernels/finish_pass.hpp). One
// parallel region: each thread runs the pair
// pass over its range of blocks (pair_forces.hpp), then, without a barrier,
// the finish pass over its finish range from the top down
// (finish_pass.hpp), each block as soon as the pair pass has run every
// block within the near list's reach of it (owners and partners of a pair
// are at most NearList::block_reach blocks apart). Only the blocks next to
// a boundary between threads can wait, and the top-down order puts a
// thread's lowest blocks, which need the thread below it to have finished
// its pair pass, last. A barrier there made each thread wait for the other
// at every step's timing noise (on this VM a barrier alone costs 1.6 µs).
// The arithmetic of every block is that of the separate passes: the same
// bits for any thread count and any timing.
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <thread>
#include <vector>

#include "block_split.hpp"
#include "../../kernels/finish_pass.hpp"
#include "../../kernels/pair_forces.hpp"
#include "../../kernels/parallel.hpp"
#include "../timing.hpp"
#include "cycle_clock.hpp"

namespace mixstress {

struct ForcePassTimes {
  std::int64_t contacts = 0;          // touching particle pairs
  std::int64_t image_contacts = 0;    // of those, with an image (each counted on both sides of the seam)
  double largest_pair_overlap_m = 0;  // of those (the walls': WallLoad)
  DriftSums drift;                    // FinishEnd::kick_drift: the next step's drift checks
  double pair_s = 0;                  // the master thread's pair phase
  double finish_s = 0;                // the rest of the region (its finish phase, waits, the join)
  // With phase_ticks: the region's length in clock ticks (clock_ticks), and
  // the finish phases' ticks summed over the threads and the team's size.
  std::uint64_t region_ticks = 0;
  FinishPhaseTicks finish_ticks;
  int team = 1;
};

// A force pass's times into the kernel timers: the master thread's two
// phases, and with `phases` the finish pass's parts (ticks to seconds by
// the region's own length on both clocks).
inline void add_force_pass_times(KernelTimers& timers, const ForcePassTimes& ft, bool phases) {
  timers.seconds[static_cast<int>(Kernel::pair_forces)] += ft.pair_s;
  timers.seconds[static_cast<int>(Kernel::finish)] += ft.finish_s;
  if (!phases || ft.region_ticks == 0) return;
  const double s_per_tick = (ft.pair_s + ft.finish_s) / double(ft.region_ticks) / double(ft.team);
  const std::uint64_t ticks[] = {ft.finish_ticks.gather, ft.finish_ticks.walls, ft.finish_ticks.end};
  for (int k = 0; k < static_cast<int>(FinishPhase::count); ++k) timers.finish_phase_s[k] += double(ticks[k]) * s_per_tick;
}

// One step of a wait loop: a pause, and after a while a yield (the thread
// waited for may be descheduled, e.g. more threads than cores).
inline void cpu_relax(std::int64_t& spins) {
  if (++spins > 4000) {
    std::this_thread::yield();
    return;
  }
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// The wall loads are reduced in a fixed tree, so that they do not depend on
// the thread count: per block (finish_block), per chunk of kLoadChunk
// blocks in block order (by the thread whose range holds the chunk, while
// the loads are in its cache; the master summed all 211 x 5 block loads
// after the region in 3.4 µs, the other core's half coming from its cache),
// then the chunks in order.
inline constexpr std::int64_t kLoadChunk = 16;

template <class T>
void sum_chunk_loads(const WallLoad<T>* block_loads, WallLoad<T>* chunk_loads, std::int64_t c, std::int64_t blocks, int pieces) {
  WallLoad<T>* out = chunk_loads + std::size_t(c) * pieces;
  for (int k = 0; k < pieces; ++k) out[k] = WallLoad<T>{};
  for (std::int64_t b = c * kLoadChunk; b < std::min(blocks, (c + 1) * kLoadChunk); ++b)
    for (int k = 0; k < pieces; ++k) out[k] += block_loads[std::size_t(b) * pieces + k];
}

// The finish phases of block b, in order; with `ticks`, timed apart (a
// clock read per phase).
template <class Model, FinishEnd End, class T>
MIXSTRESS_INLINE void finish_one_block(const FinishPassArgs<T, Model>& fa, std::int64_t b, const WallLanes<T>& lanes,
                                       FinishPhaseTicks* ticks, DriftSums& drift) {
  if (!ticks) {
    finish_gather(fa, b);
    finish_walls<Model>(fa, b, lanes);
    finish_end<End>(fa, b, drift);
    return;
  }
  const std::uint64_t c0 = clock_ticks();
  finish_gather(fa, b);
  const std::uint64_t c1 = clock_ticks();
  finish_walls<Model>(fa, b, lanes);
  const std::uint64_t c2 = clock_ticks();
  finish_end<End>(fa, b, drift);
  const std::uint64_t c3 = clock_ticks();
  ticks->gather += c1 - c0;
  ticks->walls += c2 - c1;
  ticks->end += c3 - c2;
}

// Each piece's load: the chunks' sums in chunk order; a chunk that
// straddles two threads' ranges (which no thread summed in the region) is
// summed here.
template <class T>
void sum_piece_loads(const WallLoad<T>* block_loads, WallLoad<T>* chunk_loads, std::int64_t blocks, int pieces, const BlockSplit& split,
                     int team, WallLoad<T>* load) {
  const std::int64_t chunks = (blocks + kLoadChunk - 1) / kLoadChunk;
  for (std::int64_t c = 0; c < chunks; ++c) {
    const std::int64_t b0 = c * kLoadChunk, b1 = std::min(blocks, b0 + kLoadChunk) - 1;
    bool whole = false;
    for (int u = 0; u < team && !whole; ++u) {
      std::int64_t first, last;
      split.range(u, team, blocks, first, last);
      whole = first <= b0 && b1 < last;
    }
    if (!whole) sum_chunk_loads(block_loads, chunk_loads, c, blocks, pieces);
  }
  for (int k = 0; k < pieces; ++k) load[k] = WallLoad<T>{};
  for (std::int64_t c = 0; c < chunks; ++c)
    for (int k = 0; k < pieces; ++k) load[k] += chunk_loads[std::size_t(c) * pieces + k];
}

// The pair pass's views of the containers (the kernels see only these).
template <class T, class Model>
PairPassArgs<T, Model> pair_pass_args(ParticleStore<T>& store, std::int64_t owned, const NearList<T>& near,
                                      const PairTable<T, Model>& table, PairBuffers<T>& buffers, ContactClock<T> clock) {
  return {view(store),
          view(buffers),
          near.upper_offset.data(),
          near.owner.data(),
          near.partner.data(),
          near.touch_reach2.data(),
          near.share.data(),
          table.constants.data(),
          table.materials,
          owned,
          clock,
          store.size() > std::size_t(owned)};
}

// `End`: how each block ends (finish_pass.hpp); domain_lo, domain_hi bound
// the domain for FinishEnd::kick_drift's check. The passes run over the
// first `owned` particles of the store (the rest are images, which own no
// pairs and get no forces: host/half_turn.hpp).
template <class Model, FinishEnd End, class T>
ForcePassTimes force_pass(ParticleStore<T>& store, std::int64_t owned, const NearList<T>& near, const PairTable<T, Model>& table,
                          PairBuffers<T>& buffers, const WallPass<T>& walls, ContactClock<T> clock, Vec3<T> gravity, Vec3<T> domain_lo,
                          Vec3<T> domain_hi, std::vector<WallLoad<T>>& block_loads, WallLoad<T>* load, BlockSplit& pair_split,
                          BlockSplit& finish_split, std::vector<FinishPhaseTicks>* phase_ticks = nullptr) {
  const std::int64_t n = owned;
  const std::int64_t blocks = pair_block_count(n);
  const bool parallel = n >= kParallelMinParticles;
  buffers.lanes.resize(std::size_t(parallel ? omp_get_max_threads() : 1));
  const int pieces = walls.pieces;
  // Per block, then (after them) per chunk of kLoadChunk blocks.
  const std::int64_t chunks = (blocks + kLoadChunk - 1) / kLoadChunk;
  block_loads.resize(std::size_t(blocks + chunks) * pieces);
  WallLoad<T>* chunk_loads = block_loads.data() + std::size_t(blocks) * pieces;
  const PairPassArgs<T, Model> pa = pair_pass_args(store, owned, near, table, buffers, clock);
  if (phase_ticks) phase_ticks->assign(buffers.lanes.size(), FinishPhaseTicks{});
  const FinishPassArgs<T, Model> fa{
      view(store), view(buffers), near.lower_offset.data(), near.lower_owner.data(), &walls, &table, block_loads.data(), n, clock, gravity,
      domain_lo,   domain_hi};
  FinishPhaseTicks* const all_ticks = phase_ticks ? phase_ticks->data() : nullptr;
  const std::int64_t reach = near.block_reach;
  LaneStorage<T>* storage = buffers.lanes.data();
  ForcePassTimes times;
  std::int64_t contacts = 0, image_contacts = 0, outside = 0;
  double speed2 = 0, largest_overlap = 0;
  int ran_team = 1;  // the team the region ran with (its ranges hold the chunks)
  pair_split.start(blocks);
  finish_split.start(blocks);
  const std::uint64_t ticks0 = phase_ticks ? clock_ticks() : 0;
  const double t0 = omp_get_wtime();
#pragma omp parallel if (parallel) reduction(+ : contacts, image_contacts, outside) reduction(max : speed2, largest_overlap)
  {
    const int t = omp_get_thread_num(), team = omp_get_num_threads();
    const ContactLanes<T> lanes = storage[parallel ? t : 0].lanes();
    T overlap = 0;
    pair_split.run(t, team, blocks, [&](std::int64_t b) {
      const PairBlockCounts c = pair_block<Model>(pa, b, lanes, overlap);
      contacts += c.touching;
      image_contacts += c.with_image;
    });
    largest_overlap = std::max(largest_overlap, double(overlap));
    if (t == 0) times.pair_s = omp_get_wtime() - t0;
    // Seconds spent waiting until the pair pass has run [b - reach, b + reach].
    const auto ready = [&](std::int64_t b) {
      const std::int64_t lo = std::max<std::int64_t>(0, b - reach), hi = std::min(blocks - 1, b + reach);
      if (pair_split.done(lo, hi, team, blocks)) return 0.0;
      const double w0 = omp_get_wtime();
      for (std::int64_t spins = 0; !pair_split.done(lo, hi, team, blocks);) cpu_relax(spins);
      return omp_get_wtime() - w0;
    };
    DriftSums drift;  // an integer sum and a maximum: the same for any split
    const int slot = parallel ? t : 0;
    const WallLanes<T> wall_lanes = walls.lanes[slot].lanes();
    FinishPhaseTicks* const ticks = all_ticks ? all_ticks + slot : nullptr;
    finish_split.run_down(t, team, blocks, ready, [&](std::int64_t b) { finish_one_block<Model, End>(fa, b, wall_lanes, ticks, drift); });
    outside += drift.outside;
    speed2 = std::max(speed2, drift.speed2);
    // The chunks wholly in this thread's range, summed while their block
    // loads are in its cache.
    if (t == 0) ran_team = team;
    std::int64_t first, last;
    finish_split.range(t, team, blocks, first, last);
    for (std::int64_t c = (first + kLoadChunk - 1) / kLoadChunk; c < chunks && std::min(blocks, (c + 1) * kLoadChunk) <= last; ++c)
      sum_chunk_loads(block_loads.data(), chunk_loads, c, blocks, pieces);
  }
  times.finish_s = omp_get_wtime() - t0 - times.pair_s;
  if (phase_ticks) {
    times.region_ticks = clock_ticks() - ticks0;
    for (const FinishPhaseTicks& u : *phase_ticks) {
      times.finish_ticks.gather += u.gather;
      times.finish_ticks.walls += u.walls;
      times.finish_ticks.end += u.end;
    }
  }
  times.team = ran_team;
  times.contacts = contacts;
  times.image_contacts = image_contacts;
  times.largest_pair_overlap_m = largest_overlap;
  times.drift = {outside, speed2};
  sum_piece_loads(block_loads.data(), chunk_loads, blocks, pieces, finish_split, ran_team, load);
  return times;
}

}  // namespace mixstress
