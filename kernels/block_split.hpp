#pragma once
// Contiguous ranges of blocks per thread with about equal work. A bed
// sorted bottom to top has more contacts, and all the blade and base
// contacts, in its lower half: an even split of the blocks left one of two
// threads idle for 30 % of the pair pass (measured: 647 against 446
// kcycles per step). The ranges stay contiguous because each thread then
// finds its particles in its own cache from the pass before (a dynamic
// schedule was much slower, docs/performance.md). Results never depend on
// the split: each block's arithmetic is the same whichever thread does it.
#include <cstdint>
#include <vector>

namespace mixstress {

struct BlockSplit {
  std::vector<std::int64_t> begin;  // threads + 1 entries: thread t runs blocks [begin[t], begin[t+1])

  // Thread t takes the blocks whose cost prefix falls in its t-th of the total.
  void balance(const std::vector<double>& cost, int threads) {
    const std::int64_t blocks = static_cast<std::int64_t>(cost.size());
    double total = 0;
    for (double c : cost) total += c;
    begin.assign(std::size_t(threads) + 1, blocks);
    begin[0] = 0;
    double prefix = 0;
    int t = 1;
    for (std::int64_t b = 0; b < blocks && t < threads; ++b) {
      while (t < threads && prefix >= total * t / threads) begin[t++] = b;
      prefix += cost[std::size_t(b)];
    }
    for (; t < threads; ++t) begin[t] = blocks;
  }

  // The range of thread t of a team of `team`; an even split if the team is
  // not the one the split was balanced for (the thread count changed since).
  void range(int t, int team, std::int64_t blocks, std::int64_t& first, std::int64_t& last) const {
    if (team + 1 == static_cast<int>(begin.size()) && begin.back() == blocks) {
      first = begin[t];
      last = begin[t + 1];
    } else {
      first = blocks * t / team;
      last = blocks * (t + 1) / team;
    }
  }
};

}  // namespace mixstress
