// The same run on 1, 2 and 4 threads (4 oversubscribes this machine) gives
// bitwise identical particle states and impeller loads.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include "../host/openmp/block_split.hpp"
#include "mixer_fixture.hpp"

namespace mixstress::testing {
namespace {

struct Final {
  std::vector<Vec3<double>> x, v, w;
  std::vector<std::int32_t> id;
  double torque_z;
  std::int64_t near_builds;
};

// fused: as run() does (each step's finish pass runs the next one's
// drift); otherwise a separate drift pass per step.
Final run_on(int threads, double near_shell_fraction = 0.1, bool fused = true) {
  omp_set_num_threads(threads);
  auto s = small_mixer(1500, 200);  // faster impeller: more contacts and sliding in a short run
  s.edit_settings().near_shell_fraction = near_shell_fraction;
  for (int k = 0; k < 6000; ++k) {
    s.step({.read_particles = !(fused && k + 1 < 6000)});  // as run() does, or not fused
    if (k == 0) {
      EXPECT_EQ(s.drift_ahead(), fused);  // fused only if asked
    }
  }
  EXPECT_FALSE(s.drift_ahead());
  return {s.particles.position, s.particles.velocity, s.particles.angular_velocity, s.particles.id, double(s.body_load(0).torque.z),
          s.near_list().builds};
}

TEST(Determinism, BitwiseIdenticalForOneTwoAndFourThreads) {
  const Final one = run_on(1);
  // The run must have moved things, or the comparison proves nothing.
  double moved = 0;
  for (const auto& v : one.v) moved = std::max(moved, norm(v));
  EXPECT_GT(moved, 0.1);
  for (int threads : {2, 4}) {
    const Final other = run_on(threads);
    EXPECT_TRUE(same_bits(one.id, other.id)) << threads << " threads: different order";
    EXPECT_TRUE(same_bits(one.x, other.x)) << threads << " threads: positions differ";
    EXPECT_TRUE(same_bits(one.v, other.v)) << threads << " threads: velocities differ";
    EXPECT_TRUE(same_bits(one.w, other.w)) << threads << " threads: angular velocities differ";
    EXPECT_EQ(std::memcmp(&one.torque_z, &other.torque_z, sizeof(double)), 0) << threads << " threads: torque differs";
  }
}

// The drift fused into the previous step's finish pass (run, a step told nothing reads the particles after it)
// gives the bits of the separate drift pass (step()), on 1 and 2 threads.
TEST(Determinism, FusedDriftGivesTheSeparatePassBits) {
  for (int threads : {1, 2}) {
    const Final fused = run_on(threads, 0.1, true);
    const Final separate = run_on(threads, 0.1, false);
    EXPECT_TRUE(same_bits(fused.id, separate.id)) << threads << " threads";
    EXPECT_TRUE(same_bits(fused.x, separate.x)) << threads << " threads";
    EXPECT_TRUE(same_bits(fused.v, separate.v)) << threads << " threads";
    EXPECT_TRUE(same_bits(fused.w, separate.w)) << threads << " threads";
    EXPECT_EQ(std::memcmp(&fused.torque_z, &separate.torque_z, sizeof(double)), 0) << threads << " threads";
  }
}

// The near list only narrows the pairs that are tested: a thin shell (many
// near rebuilds) and a shell as wide as the skin (near list = neighbour
// list) give the same bits.
TEST(Determinism, BitwiseIndependentOfTheNearShell) {
  const Final wide = run_on(1, 1.0);
  const Final thin = run_on(1, 0.01);
  // The thin shell must really have been rebuilt often, or this proves nothing.
  EXPECT_GT(thin.near_builds, 10 * wide.near_builds);
  std::printf("near builds: %lld (shell 0.01 skin), %lld (shell = skin)\n", static_cast<long long>(thin.near_builds),
              static_cast<long long>(wide.near_builds));
  EXPECT_TRUE(same_bits(wide.id, thin.id));
  EXPECT_TRUE(same_bits(wide.x, thin.x));
  EXPECT_TRUE(same_bits(wide.v, thin.v));
  EXPECT_TRUE(same_bits(wide.w, thin.w));
  EXPECT_EQ(std::memcmp(&wide.torque_z, &thin.torque_z, sizeof(double)), 0);
}

// The threads' block ranges (which the runs above vary with the thread
// count) are contiguous, cover every block once, and share the work: no
// thread gets more than its share plus one block.
TEST(Determinism, BlockSplitBalancesContiguousRanges) {
  std::vector<double> cost;
  for (int b = 0; b < 211; ++b) cost.push_back(b < 100 ? 3.0 + (b % 7) : 1.0 + (b % 3));  // heavier bottom half
  double total = 0, heaviest = 0;
  for (double c : cost) {
    total += c;
    heaviest = std::max(heaviest, c);
  }
  for (int threads : {1, 2, 3, 4}) {
    BlockSplit split;
    split.balance(cost, threads);
    ASSERT_EQ(split.begin.size(), std::size_t(threads) + 1);
    EXPECT_EQ(split.begin.front(), 0);
    EXPECT_EQ(split.begin.back(), 211);
    for (int t = 0; t < threads; ++t) {
      std::int64_t first, last;
      split.range(t, threads, 211, first, last);
      EXPECT_EQ(first, split.begin[t]);
      EXPECT_LE(first, last);
      double mine = 0;
      for (std::int64_t b = first; b < last; ++b) mine += cost[b];
      EXPECT_LE(mine, total / threads + heaviest) << threads << " threads, thread " << t;
    }
    // Balanced for another team size: an even split instead.
    std::int64_t first, last;
    split.range(0, threads + 1, 211, first, last);
    EXPECT_EQ(first, 0);
    EXPECT_EQ(last, 211 / (threads + 1));
  }
  // An even split of this cost would give thread 0 far more than half.
  double even_half = 0;
  for (int b = 0; b < 105; ++b) even_half += cost[b];
  EXPECT_GT(even_half, 0.6 * total);
}

// run(): every block is run once, by the thread whose range holds it, in
// order; between passes start() moves a boundary towards equal times, by
// at most two blocks a pass, and only for the team the ranges are for.
TEST(Determinism, BlockSplitRunsEachRangeAndFollowsTheSlowerThread) {
  const std::int64_t blocks = 40;
  const std::vector<double> cost(blocks, 1.0);
  for (int threads : {1, 2, 3, 4}) {
    BlockSplit split;
    split.balance(cost, threads);
    const std::vector<std::int64_t> seeded = split.begin;
    // Thread 1 three times slower per block than the others, as model
    // times recorded after each pass (no clock: the sleeps of a first
    // version were stretched by a loaded machine). At equal times its range
    // would be 4-10 blocks shorter (4 to 2 threads).
    for (int pass = 0; pass < 60; ++pass) {
      const std::vector<std::int64_t> before = split.begin;
      split.start(blocks);
      for (int t = 1; t < threads; ++t) EXPECT_LE(std::abs(split.begin[t] - before[t]), 2) << "pass " << pass;
      std::vector<int> runner(blocks, -1), runs(blocks, 0);
#pragma omp parallel num_threads(threads)
      {
        const int t = omp_get_thread_num();
        std::int64_t previous = -1;
        split.run(t, omp_get_num_threads(), blocks, [&](std::int64_t b) {
          EXPECT_GT(b, previous);
          previous = b;
          runner[b] = t;
#pragma omp atomic
          runs[b] += 1;
        });
      }
      for (std::int64_t b = 0; b < blocks; ++b) ASSERT_EQ(runs[b], 1) << "block " << b;
      for (int t = 0; t < threads; ++t)
        for (std::int64_t b = split.begin[t]; b < split.begin[t + 1]; ++b) EXPECT_EQ(runner[b], t) << "block " << b;
      for (int t = 0; t < threads; ++t) split.record_busy(t, double(split.begin[t + 1] - split.begin[t]) * (t == 1 ? 3e-4 : 1e-4));
    }
    if (threads >= 2) {
      // Thread 1 lost blocks to its neighbours: its range is now shorter,
      // within the dead band (and a block) of equal times: 3 n_1 = n_other,
      // so n_1 = 40 / (3 (threads - 1) + 1).
      const double equal_times = double(blocks) / (3.0 * (threads - 1) + 1.0);
      EXPECT_LT(split.begin[2] - split.begin[1], seeded[2] - seeded[1] - 3) << threads << " threads";
      EXPECT_NEAR(double(split.begin[2] - split.begin[1]), equal_times, 2.5) << threads << " threads";
    } else {
      EXPECT_EQ(split.begin, seeded);
    }
    // A split that follows another copies its ranges and does not adapt.
    BlockSplit follower;
    follower.follow(split);
    EXPECT_EQ(follower.begin, split.begin);
    EXPECT_FALSE(follower.adaptive);
  }
}

// done(): a later phase of the same parallel region sees a range of blocks
// as done only once every block of it has been run, by whichever thread,
// and then sees what those blocks wrote (here thread 1 is slow, so thread
// 0's upper blocks, whose range reaches into thread 1's, must wait).
TEST(Determinism, BlockSplitDoneWaitsForTheBlocksOfOtherThreads) {
  const std::int64_t blocks = 40, reach = 3;
  const std::vector<double> cost(blocks, 1.0);
  for (int threads : {2, 3}) {
    BlockSplit first, second;
    first.balance(cost, threads);
    second.balance(cost, threads);
    first.start(blocks);
    second.start(blocks);
    std::vector<std::atomic<int>> written(blocks);
    for (auto& w : written) w.store(0);
    std::vector<int> seen_missing(blocks, -1);
    int waits = 0;
#pragma omp parallel num_threads(threads) reduction(+ : waits)
    {
      const int t = omp_get_thread_num(), team = omp_get_num_threads();
      first.run(t, team, blocks, [&](std::int64_t b) {
        if (t == 1) std::this_thread::sleep_for(std::chrono::microseconds(500));
        written[b].store(1, std::memory_order_relaxed);
      });
      const auto lo = [&](std::int64_t b) { return std::max<std::int64_t>(0, b - reach); };
      const auto hi = [&](std::int64_t b) { return std::min(blocks - 1, b + reach); };
      second.run_down(
          t, team, blocks,
          [&](std::int64_t b) {
            if (!first.done(lo(b), hi(b), team, blocks)) ++waits;
            while (!first.done(lo(b), hi(b), team, blocks)) std::this_thread::yield();
            return 0.0;
          },
          [&](std::int64_t b) {
            int missing = 0;
            for (std::int64_t c = lo(b); c <= hi(b); ++c) missing += written[c].load(std::memory_order_relaxed) == 0;
            seen_missing[b] = missing;
          });
    }
    for (std::int64_t b = 0; b < blocks; ++b) EXPECT_EQ(seen_missing[b], 0) << threads << " threads, block " << b;
    EXPECT_GT(waits, 0) << threads << " threads: thread 0 never had to wait, the test shows nothing";
  }
}

}  // namespace
}  // namespace mixstress::testing
