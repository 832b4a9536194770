#pragma once
// Contiguous ranges of blocks per thread with about equal work. A bed
// sorted bottom to top has more contacts, and all the blade and base
// contacts, in its lower half: an even split of the blocks left one of two
// threads idle for 30 % of the pair pass (measured: 647 against 446
// kcycles per step). The ranges stay contiguous because each thread then
// finds its particles in its own cache from the pass before (a dynamic
// schedule was much slower, docs/performance.md). Results never depend on
// the split: each block's arithmetic is the same whichever thread does it.
//
// The split is static, but the two vCPUs are not equally fast from moment
// to moment (one ran a pass 27 % longer than the other on the same work,
// and which one varies from run to run), so `run` moves the seam between
// each pair of threads (0-1, 2-3, ...) dynamically: the first walks from the
// start of its range upwards, the second from the end of its range
// downwards, and each goes on into the other's range until it meets a
// block already claimed. Each block is claimed once (an atomic exchange per
// block: scheduling, not force accumulation), the ranges stay contiguous,
// and `realised` gives them to the next pass (the kick + drift, which
// starts from them with a seam of its own), so each thread finds its
// particles in its own cache.
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

namespace mixstress {

struct BlockSplit {
  std::vector<std::int64_t> begin;  // threads + 1 entries: thread t runs blocks [begin[t], begin[t+1])

  BlockSplit() = default;
  // A copy (of a whole simulation) takes the ranges; its claims start afresh.
  BlockSplit(const BlockSplit& o) : begin(o.begin) {}
  BlockSplit& operator=(const BlockSplit& o) {
    begin = o.begin;
    return *this;
  }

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

  // Before a pass over `blocks` blocks (outside the parallel region): no
  // block claimed yet. Grows the claims only when the block count does.
  void start(std::int64_t blocks) {
    if (blocks > claim_capacity_) {
      claims_ = std::make_unique<std::atomic<std::uint64_t>[]>(std::size_t(blocks));
      for (std::int64_t b = 0; b < blocks; ++b) claims_[b].store(0, std::memory_order_relaxed);
      claim_capacity_ = blocks;
    }
    seams_.resize(begin.size());
    blocks_run_ = blocks;
    ++pass_;
  }

  // Thread t of a team of `team` calls f(b) for the blocks it claims; every
  // block of [0, blocks) is run once by the team (after start(blocks)).
  template <class F>
  void run(int t, int team, std::int64_t blocks, F&& f) {
    if (t == 0) team_run_ = team;
    std::int64_t first, last, other_first, other_last;
    range(t, team, blocks, first, last);
    if (t % 2 == 0 && t + 1 < team) {  // walks up, into its partner's range
      range(t + 1, team, blocks, other_first, other_last);
      std::int64_t b = first;
      for (; b < other_last && claim(b); ++b) f(b);
      if (std::size_t(t) + 1 < seams_.size()) seams_[t + 1] = b;
    } else if (t % 2 == 1) {  // walks down, into its partner's range
      range(t - 1, team, blocks, other_first, other_last);
      for (std::int64_t b = last - 1; b >= other_first && claim(b); --b) f(b);
    } else {  // the last of an odd team: alone
      for (std::int64_t b = first; b < last; ++b) f(b);
    }
  }

  // The ranges the last pass really ran, as boundaries in blocks (team + 1
  // entries), or empty if it ran on a team the split was not made for.
  void realised(std::vector<std::int64_t>& out) const {
    out.clear();
    const int team = team_run_;
    if (team + 1 != static_cast<int>(begin.size()) || begin.back() != blocks_run_) return;
    out = begin;
    for (int t = 1; t < team; t += 2) out[t] = seams_[t];
  }

 private:
  bool claim(std::int64_t b) { return claims_[b].exchange(pass_, std::memory_order_acq_rel) != pass_; }

  std::unique_ptr<std::atomic<std::uint64_t>[]> claims_;  // per block: the pass that claimed it
  std::int64_t claim_capacity_ = 0;
  std::uint64_t pass_ = 0;
  std::int64_t blocks_run_ = 0;
  std::vector<std::int64_t> seams_;  // [t] for odd t: first block its partner t - 1 did not run
  int team_run_ = 0;
};

}  // namespace mixstress
