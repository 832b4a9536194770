// kick_drift's AVX-512 path (double) against the portable loop it stands in
// for: the same bits of every particle's position and velocities, a partial
// last group included, and the same checks (largest displacement and speed,
// a particle outside the box, a NaN).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "../kernels/finish_pass.hpp"
#include "../host/openmp/kick_drift.hpp"
#include "../kernels/integrate.hpp"

namespace mixstress {
namespace {

ParticleStore<double> random_store(int n, unsigned seed) {
  ParticleStore<double> s;
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < n; ++i) {
    s.push_back({.position = {0.05 * u(g), 0.05 * u(g), 0.05 * u(g)},
                 .velocity = {u(g), u(g), u(g)},
                 .angular_velocity = {100 * u(g), 100 * u(g), 100 * u(g)},
                 .radius = 0.0015,
                 .inv_mass = 1e4 * (1.5 + u(g)),
                 .inv_inertia = 1e9 * (1.5 + u(g)),
                 .material = 0});
    s.force[i] = {1e-3 * u(g), 1e-3 * u(g), 1e-3 * u(g)};
    s.torque[i] = {1e-6 * u(g), 1e-6 * u(g), 1e-6 * u(g)};
  }
  return s;
}

bool same_bits(const std::vector<Vec3<double>>& a, const std::vector<Vec3<double>>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3<double>)) == 0;
}

TEST(KickDrift, VectorPathGivesThePortableBits) {
#ifndef MIXSTRESS_AVX512
  GTEST_SKIP() << "built without AVX-512: only the portable loop exists";
#else
  const Vec3<double> g{0, 0, -9.81}, lo{-0.06, -0.06, -0.06}, hi{0.06, 0.06, 0.06};
  for (int n : {1, 7, 8, 13, 64, 1003}) {
    ParticleStore<double> a = random_store(n, 17u + unsigned(n)), b = a;
    // Round 1 puts the last particle outside the box, round 2 also makes a
    // velocity NaN (in a and b alike).
    for (int round = 0; round < 3; ++round) {
      if (round == 1) a.position[n - 1].x = b.position[n - 1].x = 0.07;
      if (round == 2) a.velocity[0].y = b.velocity[0].y = std::nan("");
      const DriftSums vec = kick_drift_range(view(a), 0, n, 1e-4, g, lo, hi);
      const DriftSums port = kick_drift_range<double>(view(b), 0, n, 1e-4, g, lo, hi);
      EXPECT_TRUE(same_bits(a.position, b.position)) << n << " particles, round " << round;
      EXPECT_TRUE(same_bits(a.velocity, b.velocity)) << n << " particles, round " << round;
      EXPECT_TRUE(same_bits(a.angular_velocity, b.angular_velocity)) << n << " particles, round " << round;
      if (round == 0) {
        // A sum of three squares, whose order of addition the compiler picks
        // for the portable loop (it differs between its vector body and its
        // remainder): equal to the last bit or so.
        EXPECT_NEAR(vec.speed2, port.speed2, 4e-16 * port.speed2);
        EXPECT_GT(vec.speed2, 0.1);
      }
      // One counts coordinates, the other particles: only none against
      // some is compared.
      EXPECT_EQ(vec.outside > 0, round > 0) << n << " particles, round " << round;
      EXPECT_EQ(port.outside > 0, round > 0) << n << " particles, round " << round;
    }
  }
#endif
}

// The finish pass's closing kick fused with the next step's kick and drift
// (velocities kicked twice in registers) against the two separate passes:
// the same bits and sums, a partial last group included.
TEST(KickDrift, FusedClosingKickAndDriftGiveTheSeparateBits) {
#ifndef MIXSTRESS_AVX512
  GTEST_SKIP() << "built without AVX-512: the fused range is the two separate calls";
#else
  const Vec3<double> g{0, 0, -9.81}, lo{-0.06, -0.06, -0.06}, hi{0.06, 0.06, 0.06};
  for (int n : {3, 8, 61, 64}) {
    ParticleStore<double> a = random_store(n, 29u + unsigned(n)), b = a;
    a.position[n - 1].x = b.position[n - 1].x = 0.07;  // outside the box
    const DriftSums fused = closing_kick_drift_range(view(a), 0, n, 1e-4, g, lo, hi);
    closing_kick(view(b), 0, n, 0.5e-4, g);
    const DriftSums separate = kick_drift_range(view(b), 0, n, 1e-4, g, lo, hi);
    EXPECT_TRUE(same_bits(a.position, b.position)) << n;
    EXPECT_TRUE(same_bits(a.velocity, b.velocity)) << n;
    EXPECT_TRUE(same_bits(a.angular_velocity, b.angular_velocity)) << n;
    EXPECT_EQ(std::memcmp(&fused.speed2, &separate.speed2, sizeof(double)), 0) << n;
    EXPECT_EQ(fused.outside, separate.outside) << n;
    EXPECT_GT(fused.outside, 0) << n << ": the particle should have left the box";
    EXPECT_FALSE(same_bits(a.velocity, random_store(n, 29u + unsigned(n)).velocity)) << n << ": nothing was kicked";
  }
#endif
}

// Thread ranges from a force pass that no longer cover the store (particles
// added since) are ignored: every particle is still kicked and drifted,
// with the bits of a run given no ranges; ranges that do cover it give the
// same bits too (the split never changes a result).
TEST(KickDrift, ThreadRangesNeverLeaveParticlesOut) {
  const Vec3<double> g{0, 0, -9.81}, lo{-0.06, -0.06, -0.06}, hi{0.06, 0.06, 0.06};
  const int n = 200;  // 4 blocks of 64
  const ParticleStore<double> start = random_store(n, 3u);
  ParticleStore<double> plain = start;
  BlockSplit even;
  kick_drift(plain, 1e-5, g, lo, hi, even);
  for (const std::vector<std::int64_t>& ranges : {std::vector<std::int64_t>{0, 1}, std::vector<std::int64_t>{0, 4}}) {
    ParticleStore<double> ranged = start;
    BlockSplit split;
    split.begin = ranges;
    kick_drift(ranged, 1e-5, g, lo, hi, split);
    EXPECT_TRUE(same_bits(ranged.position, plain.position)) << ranges.back() << " blocks";
    EXPECT_TRUE(same_bits(ranged.velocity, plain.velocity)) << ranges.back() << " blocks";
  }
  EXPECT_FALSE(same_bits(plain.position, start.position));  // something moved
}

// The finish pass's closing kick of a block (closing_kick) against
// kick_one per particle: the same bits, a partial last group included.
TEST(KickDrift, ClosingKickOfABlockGivesKickOneBits) {
  const Vec3<double> g{0, 0, -9.81};
  for (int n : {3, 8, 61, 64}) {
    ParticleStore<double> a = random_store(n, 5u + unsigned(n)), b = a;
    closing_kick(view(a), 0, n, 5e-5, g);
    const ParticleView<double> pb = view(b);
    for (int i = 0; i < n; ++i) kick_one(pb, i, 5e-5, g, b.force[i], b.torque[i]);
    EXPECT_TRUE(same_bits(a.force, b.force)) << n;
    EXPECT_TRUE(same_bits(a.torque, b.torque)) << n;
    EXPECT_TRUE(same_bits(a.velocity, b.velocity)) << n;
    EXPECT_TRUE(same_bits(a.angular_velocity, b.angular_velocity)) << n;
    EXPECT_FALSE(same_bits(a.velocity, random_store(n, 5u + unsigned(n)).velocity)) << n << ": nothing was kicked";
  }
}

}  // namespace
}  // namespace mixstress
