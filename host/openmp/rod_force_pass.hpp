#pragma once
// The rods' passes (kernels/rod_pair_pass.hpp, rod_wall_pass.hpp,
// rod_integrate.hpp) on a team of threads: each thread a static range of
// whole blocks (kPairBlock particles); the pair pass of every range before
// any gather (a barrier), then per block the gather of the partners' shares
// (finish_gather), the wall contacts and, if asked, the closing half kick.
// Each thread its own lanes, and its range of blocks balanced by work.
// Every particle's sum is in a fixed order and the wall loads are reduced
// per block, then in block order: the same bits on any thread count. The
// master thread's time to the barrier goes to *pair_s (its pair phase),
// the rest of the region and the loads' sum to *finish_s, as the sphere
// engine splits its force pass (host/openmp/force_pass.hpp).
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "../../kernels/finish_pass.hpp"
#include "../../kernels/near_list.hpp"
#include "../../kernels/rod_integrate.hpp"
#include "../../kernels/rod_pair_pass.hpp"
#include "../../kernels/rod_wall_pass.hpp"
#include "block_split.hpp"

namespace mixstress {

// What the rods' passes keep between calls, per engine: the wall loads per
// block, each thread's lanes (grown, not shrunk, to the team) and the
// threads' ranges of blocks, balanced by work (seed_block_ranges, then the
// passes' own times: host/openmp/block_split.hpp). The kick and drift run
// the finish pass's ranges, so a block's particles stay on the core that
// finished them.
template <class T>
struct RodPassTeam {
  std::vector<WallLoad<T>> block_loads;
  std::vector<RodLaneStorage<T>> lanes;
  BlockSplit pair_split, finish_split;
};

template <class Model, class T>
RodPairSums rod_force_pass(const RodPairArgs<T, Model>& pairs, const NearList<T>& near, const RodWallArgs<T, Model>& walls,
                           RodPassTeam<T>& team, WallLoad<T>* loads, bool closing_kick, T half_dt, Vec3<T> gravity, std::int64_t n,
                           double* pair_s = nullptr, double* finish_s = nullptr) {
  const double t0 = omp_get_wtime();
  double t_barrier = t0;
  const std::int64_t blocks = pair_block_count(n);
  const int pieces = walls.pieces;
  std::vector<WallLoad<T>>& block_loads = team.block_loads;
  block_loads.resize(std::size_t(std::max<std::int64_t>(blocks, 1)) * std::size_t(std::max(pieces, 1)));
  FinishPassArgs<T, Model> gather{};
  gather.p = pairs.entries.p;
  gather.buf = pairs.entries.buf;
  gather.lower_offset = near.lower_offset.data();
  gather.lower_owner = near.lower_owner.data();
  gather.n = n;
  if (team.lanes.size() < std::size_t(omp_get_max_threads())) team.lanes.resize(std::size_t(omp_get_max_threads()));
  team.pair_split.start(blocks);
  team.finish_split.start(blocks);
  std::int64_t contacts = 0;
  double largest = 0;
#pragma omp parallel reduction(+ : contacts) reduction(max : largest)
  {
    const int t = omp_get_thread_num(), size = omp_get_num_threads();
    const RodLanes<T> lanes = team.lanes[std::size_t(t)].lanes();
    team.pair_split.run_range(t, size, blocks, [&](std::int64_t b0, std::int64_t b1) {
      const RodPairSums s = rod_pair_range(pairs, std::min(n, b0 * kPairBlock), std::min(n, b1 * kPairBlock), lanes);
      contacts += s.contacts;
      largest = std::max(largest, s.largest_overlap_m);
    });
    if (t == 0) t_barrier = omp_get_wtime();
#pragma omp barrier
    team.finish_split.run(t, size, blocks, [&](std::int64_t b) {
      const std::int64_t first = b * kPairBlock, last = std::min(n, first + kPairBlock);
      finish_gather(gather, b);
      rod_walls_range(walls, first, last, block_loads.data() + std::size_t(b) * pieces, rod_wall_lanes(lanes));
      if (closing_kick) rod_closing_kick_range(pairs.entries.p, first, last, half_dt, gravity);
    });
  }
  for (int k = 0; k < pieces; ++k) loads[k] = WallLoad<T>{};
  for (std::int64_t b = 0; b < blocks; ++b)
    for (int k = 0; k < pieces; ++k) loads[k] += block_loads[std::size_t(b) * pieces + k];
  const double t1 = omp_get_wtime();
  if (pair_s) *pair_s += t_barrier - t0;
  if (finish_s) *finish_s += t1 - t_barrier;
  return {contacts, largest};
}

// The opening half kick and drift of every particle, on the ranges of
// `split` (the finish pass's).
template <class T>
RodDriftSums rod_kick_drift(const ParticleView<T>& p, std::int64_t n, T dt, Vec3<T> gravity, Vec3<T> lo, Vec3<T> hi,
                            const BlockSplit& split) {
  std::int64_t outside = 0;
  double speed = 0;
  const std::int64_t blocks = pair_block_count(n);
#pragma omp parallel reduction(+ : outside) reduction(max : speed)
  {
    std::int64_t b0, b1;
    split.range(omp_get_thread_num(), omp_get_num_threads(), blocks, b0, b1);
    const RodDriftSums s = rod_kick_drift_range(p, std::min(n, b0 * kPairBlock), std::min(n, b1 * kPairBlock), dt, gravity, lo, hi);
    outside += s.outside;
    speed = std::max(speed, s.max_point_speed);
  }
  return {outside, speed};
}

}  // namespace mixstress
