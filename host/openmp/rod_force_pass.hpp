#pragma once
// The rods' passes (kernels/rod_pair_pass.hpp, rod_wall_pass.hpp,
// rod_integrate.hpp) on a team of threads: each thread a static range of
// whole blocks (kPairBlock particles); the pair pass of every range before
// any gather (a barrier), then per block the gather of the partners' shares
// (finish_gather), the wall contacts and, if asked, the closing half kick.
// Each thread its own lanes (grown, not shrunk, to the team).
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

namespace mixstress {

// Thread t's blocks of `blocks`, as particles [i0, i1) of n.
inline void rod_thread_range(int t, int team, std::int64_t n, std::int64_t& i0, std::int64_t& i1) {
  const std::int64_t blocks = pair_block_count(n);
  i0 = std::min(n, blocks * t / team * kPairBlock);
  i1 = std::min(n, blocks * (t + 1) / team * kPairBlock);
}

template <class Model, class T>
RodPairSums rod_force_pass(const RodPairArgs<T, Model>& pairs, const NearList<T>& near, const RodWallArgs<T, Model>& walls,
                           std::vector<WallLoad<T>>& block_loads, std::vector<RodLaneStorage<T>>& lanes, WallLoad<T>* loads,
                           bool closing_kick, T half_dt, Vec3<T> gravity, std::int64_t n, double* pair_s = nullptr,
                           double* finish_s = nullptr) {
  const double t0 = omp_get_wtime();
  double t_barrier = t0;
  const std::int64_t blocks = pair_block_count(n);
  const int pieces = walls.pieces;
  block_loads.resize(std::size_t(std::max<std::int64_t>(blocks, 1)) * std::size_t(std::max(pieces, 1)));
  FinishPassArgs<T, Model> gather{};
  gather.p = pairs.entries.p;
  gather.buf = pairs.entries.buf;
  gather.lower_offset = near.lower_offset.data();
  gather.lower_owner = near.lower_owner.data();
  gather.n = n;
  if (lanes.size() < std::size_t(omp_get_max_threads())) lanes.resize(std::size_t(omp_get_max_threads()));
  std::int64_t contacts = 0;
  double largest = 0;
#pragma omp parallel reduction(+ : contacts) reduction(max : largest)
  {
    std::int64_t i0, i1;
    rod_thread_range(omp_get_thread_num(), omp_get_num_threads(), n, i0, i1);
    const RodPairSums s = rod_pair_range(pairs, i0, i1, lanes[std::size_t(omp_get_thread_num())].lanes());
    contacts += s.contacts;
    largest = std::max(largest, s.largest_overlap_m);
    if (omp_get_thread_num() == 0) t_barrier = omp_get_wtime();
#pragma omp barrier
    for (std::int64_t b = i0 / kPairBlock; b * kPairBlock < i1; ++b) {
      const std::int64_t first = b * kPairBlock, last = std::min(n, first + kPairBlock);
      finish_gather(gather, b);
      rod_walls_range(walls, first, last, block_loads.data() + std::size_t(b) * pieces,
                      rod_wall_lanes(lanes[std::size_t(omp_get_thread_num())].lanes()));
      if (closing_kick) rod_closing_kick_range(pairs.entries.p, first, last, half_dt, gravity);
    }
  }
  for (int k = 0; k < pieces; ++k) loads[k] = WallLoad<T>{};
  for (std::int64_t b = 0; b < blocks; ++b)
    for (int k = 0; k < pieces; ++k) loads[k] += block_loads[std::size_t(b) * pieces + k];
  const double t1 = omp_get_wtime();
  if (pair_s) *pair_s += t_barrier - t0;
  if (finish_s) *finish_s += t1 - t_barrier;
  return {contacts, largest};
}

// The opening half kick and drift of every particle.
template <class T>
RodDriftSums rod_kick_drift(const ParticleView<T>& p, std::int64_t n, T dt, Vec3<T> gravity, Vec3<T> lo, Vec3<T> hi) {
  std::int64_t outside = 0;
  double speed = 0;
#pragma omp parallel reduction(+ : outside) reduction(max : speed)
  {
    std::int64_t i0, i1;
    rod_thread_range(omp_get_thread_num(), omp_get_num_threads(), n, i0, i1);
    const RodDriftSums s = rod_kick_drift_range(p, i0, i1, dt, gravity, lo, hi);
    outside += s.outside;
    speed = std::max(speed, s.max_point_speed);
  }
  return {outside, speed};
}

}  // namespace mixstress
