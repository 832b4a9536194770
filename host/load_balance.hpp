#pragma once
// The threads' first ranges of blocks for the pair and finish passes,
// balanced by the estimated work of each block of particles. The weights are
// cycles per item, fitted to the cycles per thread measured on two threads
// (docs/performance.md); results never depend on them, only how evenly the
// threads start. From then on the passes' own times move the boundaries
// (host/openmp/block_split.hpp).
#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include "openmp/block_split.hpp"
#include "../kernels/near_list.hpp"
#include "../kernels/pair_buffers.hpp"
#include "../kernels/pair_forces.hpp"

namespace mixstress {

struct BlockCostWeights {
  double per_block = 1;           // every block, so an empty one is not free
  double pair_near_entry = 4;     // the pair pass tests every near entry ...
  double pair_contact = 100;      // ... and lists, copies, evaluates and scatters every contact
  double finish_share = 8;        // the finish pass adds every partner's share ...
  double finish_close_wall = 70;  // ... tests every close wall piece ...
  double finish_particle = 15;    // ... and kicks every particle
};

// Seeds the two splits once (again only if the thread count changed).
template <class T>
void seed_block_ranges(std::int64_t n, const NearList<T>& near, const PairBuffers<T>& buffers, const std::vector<std::uint32_t>& wall_close,
                       int threads, BlockSplit& pair_split, BlockSplit& finish_split, const BlockCostWeights& w = {}) {
  const std::int64_t blocks = pair_block_count(n);
  if (pair_split.fits(blocks, threads) && finish_split.fits(blocks, threads)) return;
  std::vector<double> pair_cost(blocks, w.per_block), finish_cost(blocks, w.per_block);  // per block, estimated cycles
  for (std::int64_t b = 0; b < blocks; ++b) {
    const std::int64_t first = b * kPairBlock, last = std::min(n, first + kPairBlock);
    double touching = 0, close = 0;
    const std::int64_t K = buffers.points;  // touching points, per near entry
    for (std::int64_t q = near.upper_offset[first] * K; q < near.upper_offset[last] * K; ++q) touching += buffers.near_touching[q];
    for (std::int64_t i = first; i < last; ++i) close += std::popcount(wall_close[i]);
    pair_cost[b] += w.pair_near_entry * (near.upper_offset[last] - near.upper_offset[first]) + w.pair_contact * touching;
    finish_cost[b] += w.finish_share * (near.lower_offset[last] - near.lower_offset[first]) + w.finish_close_wall * close +
                      w.finish_particle * double(last - first);
  }
  pair_split.balance(pair_cost, threads);
  finish_split.balance(finish_cost, threads);
}

}  // namespace mixstress
