#pragma once
// Contiguous ranges of blocks per thread with about equal work. When the
// bed was sorted bottom to top (kernels/cell_list.hpp now sorts along x), its lower
// half had more contacts, and all the blade and base contacts: an even
// split of the blocks left one of two threads idle for 30 % of the pair
// pass (measured: 647 against 446 kcycles per step); the work of a range
// also follows the blades and the walls it holds. The ranges stay
// contiguous because each thread then finds its particles in its own
// cache from the pass before (a dynamic
// schedule was much slower, docs/performance.md). Results never depend on
// the split: each block's arithmetic is the same whichever thread does it.
//
// The split starts from estimated costs (`balance`), but the two vCPUs are
// not equally fast from moment to moment (one ran a pass 27 % longer than
// the other on the same work), so each pass times every thread's range and
// the next pass of the same split moves each boundary towards equal times
// (`start`). It moves slowly, on a smoothed imbalance, and never during a
// pass: a block that changes core pays for its particles' and partners'
// cache lines coming from the other core (2-3x the block's time,
// measured), so a seam that followed every step's noise (the threads
// meeting wherever they met) cost more than the imbalance it removed.
// `follow` gives another split's ranges to a pass that does not adapt (the
// kick + drift runs the finish pass's ranges, so its blocks stay on the
// core that finished them).
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace mixstress {

struct BlockSplit {
  std::vector<std::int64_t> begin;  // threads + 1 entries: thread t runs blocks [begin[t], begin[t+1])
  bool adaptive = true;             // start() moves the boundaries from the last pass's times

  BlockSplit() = default;
  // A copy (of a whole simulation) takes the ranges; its timing and progress start afresh.
  BlockSplit(const BlockSplit& o) : begin(o.begin), adaptive(o.adaptive) {}
  BlockSplit& operator=(const BlockSplit& o) {
    begin = o.begin;
    adaptive = o.adaptive;
    reset_timing();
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
    reset_timing();
  }

  // The ranges are made for `blocks` blocks and a team of `team`.
  bool fits(std::int64_t blocks, int team) const { return team + 1 == static_cast<int>(begin.size()) && begin.back() == blocks; }

  // Another split's ranges, as they are now (this one does not adapt).
  void follow(const BlockSplit& o) {
    begin = o.begin;
    adaptive = false;
    reset_timing();
  }

  // The range of thread t of a team of `team`; an even split if the team is
  // not the one the split was made for (the thread count changed since).
  void range(int t, int team, std::int64_t blocks, std::int64_t& first, std::int64_t& last) const {
    if (fits(blocks, team)) {
      first = begin[t];
      last = begin[t + 1];
    } else {
      first = blocks * t / team;
      last = blocks * (t + 1) / team;
    }
  }

  // Before a pass over `blocks` blocks (outside the parallel region): each
  // boundary moved from the times of the last pass, if it ran on the team
  // the ranges are for. The imbalance, in blocks, is smoothed over passes
  // and a boundary moves by whole blocks, at most kMaxMove per pass.
  void start(std::int64_t blocks) {
    const int team = static_cast<int>(begin.size()) - 1;
    if (adaptive && team >= 2 && ran_team_ == team && fits(blocks, team) && busy_.size() >= begin.size()) {
      pending_.resize(std::size_t(team) + 1, 0.0);
      for (int t = 1; t < team; ++t) {
        const double n_lo = double(begin[t] - begin[t - 1]), n_hi = double(begin[t + 1] - begin[t]);
        const double busy_lo = busy_[t - 1].seconds, busy_hi = busy_[t].seconds;
        const double per_block = (n_lo > 0 ? busy_lo / n_lo : 0) + (n_hi > 0 ? busy_hi / n_hi : 0);
        // Blocks to move from the upper thread to the lower one for equal times.
        const double imbalance = per_block > 0 ? (busy_hi - busy_lo) / per_block : 0;
        pending_[t] = (1 - kSmoothing) * pending_[t] + kSmoothing * imbalance;
        const double move =
            std::abs(pending_[t]) < kDeadBand ? 0.0 : std::clamp(std::trunc(pending_[t]), -double(kMaxMove), double(kMaxMove));
        const std::int64_t b = std::clamp<std::int64_t>(begin[t] + std::int64_t(move), begin[t - 1], begin[t + 1]);
        pending_[t] -= double(b - begin[t]);
        begin[t] = b;
      }
    }
    if (busy_.size() < begin.size()) busy_.resize(begin.size());
    const std::size_t slots = std::max<std::size_t>(begin.size(), std::size_t(omp_get_max_threads()) + 1);
    if (progress_slots_ < slots) {
      progress_ = std::make_unique<Progress[]>(slots);
      progress_slots_ = slots;
    }
    for (std::size_t t = 0; t < progress_slots_; ++t) progress_[t].done.store(0, std::memory_order_relaxed);
    ran_team_ = 0;
  }

  // Thread t of a team of `team` calls f(b) for each block of its range, in
  // order, and times them. After each block it publishes how many it has
  // done, so that a later phase of the same parallel region can wait for
  // exactly the blocks it needs (`done`) instead of for all of them.
  template <class F>
  void run(int t, int team, std::int64_t blocks, F&& f) {
    std::int64_t first, last;
    range(t, team, blocks, first, last);
    const double t0 = omp_get_wtime();
    for (std::int64_t b = first; b < last; ++b) {
      f(b);
      progress_[t].done.store(b + 1 - first, std::memory_order_release);
    }
    record_busy(t, omp_get_wtime() - t0);
    if (t == 0) ran_team_ = team;
  }

  // The same with the whole range at once, f(first, last) (for a pass that
  // runs its range in rounds across block boundaries); no progress is
  // published.
  template <class F>
  void run_range(int t, int team, std::int64_t blocks, F&& f) {
    std::int64_t first, last;
    range(t, team, blocks, first, last);
    const double t0 = omp_get_wtime();
    f(first, last);
    record_busy(t, omp_get_wtime() - t0);
    if (t == 0) ran_team_ = team;
  }

  // The same, from the end of the range down, calling ready(b) before each
  // f(b); ready returns the seconds it spent waiting, which are not counted
  // as the thread's work.
  template <class Ready, class F>
  void run_down(int t, int team, std::int64_t blocks, Ready&& ready, F&& f) {
    std::int64_t first, last;
    range(t, team, blocks, first, last);
    const double t0 = omp_get_wtime();
    double waited = 0;
    for (std::int64_t b = last - 1; b >= first; --b) {
      waited += ready(b);
      f(b);
    }
    record_busy(t, omp_get_wtime() - t0 - waited);
    if (t == 0) ran_team_ = team;
  }

  // Thread t's working time in the last pass, which the next start() balances
  // (run and run_down record the clock's; a test can record model times
  // after the pass instead, so that the adaptation is tested without a clock).
  void record_busy(int t, double seconds) {
    if (std::size_t(t) < busy_.size()) busy_[std::size_t(t)].seconds = seconds;
  }

  // Whether the team's run() has finished every block of [lo, hi] (inside
  // the parallel region of that run; acquires what those blocks wrote).
  bool done(std::int64_t lo, std::int64_t hi, int team, std::int64_t blocks) const {
    for (int u = 0; u < team; ++u) {
      std::int64_t first, last;
      range(u, team, blocks, first, last);
      const std::int64_t top = std::min(hi, last - 1);
      if (std::max(lo, first) > top) continue;
      if (progress_[u].done.load(std::memory_order_acquire) < top + 1 - first) return false;
    }
    return true;
  }

 private:
  static constexpr double kSmoothing = 0.1;    // weight of the last pass in the smoothed imbalance
  static constexpr double kDeadBand = 1.5;     // blocks of smoothed imbalance before a boundary moves
  static constexpr std::int64_t kMaxMove = 2;  // blocks per boundary per pass

  void reset_timing() {
    pending_.assign(begin.size(), 0.0);
    ran_team_ = 0;
  }

  struct alignas(64) Busy {  // one cache line per thread
    double seconds = 0;
  };
  struct alignas(64) Progress {  // blocks of its range a thread has run in this pass
    std::atomic<std::int64_t> done{0};
  };
  std::unique_ptr<Progress[]> progress_;
  std::size_t progress_slots_ = 0;
  std::vector<Busy> busy_;
  std::vector<double> pending_;  // per boundary: smoothed imbalance not yet acted on, in blocks
  int ran_team_ = 0;             // the team of the last pass (0: none since start)
};

}  // namespace mixstress
