// The rods' pair pass's AVX-512 moves into and out of its lanes (double,
// kernels/rod_lane_io.hpp) against the portable loops they stand in for:
// the same lanes from the same near entries, and the same bits of every
// partner share, spring, touching flag and owner sum afterwards, for counts
// that are and are not whole vectors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include "random_near_entries.hpp"
#include "../kernels/rod_lane_io.hpp"

namespace mixstress {
namespace {

struct RodScene {
  ParticleStore<double> store;
  std::vector<std::int32_t> owner, partner, share;
  PairBuffers<double> buffers;
  std::vector<RodPairScalars<double>> scalars;
};

[[maybe_unused]] RodScene random_rods(int n, int entries, unsigned seed) {
  RodScene s;
  s.store.with_orientation = true;
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < n; ++i) {
    const double qw = u(g), qx = u(g), qy = u(g), qz = u(g), norm = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
    ParticleStore<double>::Record r = random_particle(g);
    r.orientation = {qw / norm, qx / norm, qy / norm, qz / norm};
    r.half_length = 0.002 * (1.5 + u(g));
    s.store.push_back(r);
  }
  random_near_entries(n, entries, g, s.owner, s.partner, s.share);
  fill_rod_pair_scalars(s.store, s.scalars);
  auto& b = s.buffers;
  b.force_j.assign(entries, {0, 0, 0});
  b.torque_j.assign(entries, {0, 0, 0});
  b.share_touching.assign(entries, 0);
  b.near_touching.resize(std::size_t(entries) * 2);
  for (auto& t : b.near_touching) t = std::uint8_t(g() % 2);
  b.near_tangential.resize(std::size_t(entries) * 2);
  for (auto& h : b.near_tangential) h = {1e-5 * u(g), 1e-5 * u(g), 1e-5 * u(g)};
  return s;
}

template <bool Simd>
[[maybe_unused]] RodPairSums run_rod_io(RodScene& s, std::int32_t q_first, std::int32_t q_last, RodLaneStorage<double>& storage) {
  const RodLaneSource<double> a{view(s.store), s.scalars.data(), view(s.buffers), s.owner.data(), s.partner.data(), s.share.data(), 3};
  const RodLanes<double> l = storage.lanes();
  copy_to_rod_lanes<Simd>(a, q_first, q_last, l);
  // The law's outputs: a fixed function of the lane, so both runs write the same.
  for (std::int64_t k = 0; k < q_last - q_first; ++k) {
    const double x = double(k) * 1e-3 + 0.25;
    for (int c = 0; c < 3; ++c) {
      l.f(c)[k] = x * (c + 1);
      l.t_i(c)[k] = -x * x * (c + 2);
      l.t_j(c)[k] = x / (c + 3);
      l.h(0, c)[k] = 1e-6 * x * (c - 1);
      l.h(1, c)[k] = -2e-6 * x * (c + 1);
    }
    l.touch(0)[k] = k % 3 != 0 ? 1.0 : 0.0;
    l.touch(1)[k] = k % 5 == 0 ? 1.0 : 0.0;
    l.overlap()[k] = 1e-7 * double((k * 37) % 101);
  }
  RodPairSums sums;
  write_rod_shares<Simd>(a, q_first, q_last, l, sums);
  return sums;
}

template <class X>
[[maybe_unused]] bool same_bits(const std::vector<X>& a, const std::vector<X>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(X)) == 0;
}

TEST(RodLaneIo, VectorPathGivesThePortableBits) {
#ifndef MIXSTRESS_AVX512
  GTEST_SKIP() << "built without AVX-512: only the portable loops exist";
#else
  const int n = 300, entries = 600;
  for (int count : {1, 7, 8, 9, 63, 64, 200, 256}) {
    const std::int32_t q_last = entries, q_first = q_last - count;  // ends at the last entry
    RodScene a = random_rods(n, entries, 11u + unsigned(count)), b = a;
    RodLaneStorage<double> la, lb;
    const RodPairSums sa = run_rod_io<true>(a, q_first, q_last, la);
    const RodPairSums sb = run_rod_io<false>(b, q_first, q_last, lb);
    const RodLanes<double> va = la.lanes(), vb = lb.lanes();
    // Inputs: fields 0..33 and the pair constants.
    for (int f = 0; f < 34; ++f)
      for (int k = 0; k < count; ++k)
        ASSERT_EQ(std::memcmp(va.real + f * kRodLaneStride + k, vb.real + f * kRodLaneStride + k, sizeof(double)), 0)
            << "count " << count << " field " << f << " lane " << k;
    for (int k = 0; k < count; ++k) EXPECT_EQ(va.pair_constants()[k], vb.pair_constants()[k]);
    // Lanes past the count, up to a whole vector, repeat the last entry.
    for (std::int64_t k = count; k < whole_vectors<double>(count); ++k)
      EXPECT_EQ(va.wx()[k], va.wx()[count - 1]) << "count " << count << " lane " << k;
    EXPECT_TRUE(same_bits(a.buffers.force_j, b.buffers.force_j)) << "count " << count;
    EXPECT_TRUE(same_bits(a.buffers.torque_j, b.buffers.torque_j)) << "count " << count;
    EXPECT_TRUE(same_bits(a.buffers.near_tangential, b.buffers.near_tangential)) << "count " << count;
    EXPECT_TRUE(same_bits(a.buffers.near_touching, b.buffers.near_touching)) << "count " << count;
    EXPECT_TRUE(same_bits(a.buffers.share_touching, b.buffers.share_touching)) << "count " << count;
    EXPECT_TRUE(same_bits(a.store.force, b.store.force)) << "count " << count;
    EXPECT_TRUE(same_bits(a.store.torque, b.store.torque)) << "count " << count;
    EXPECT_EQ(sa.contacts, sb.contacts);
    EXPECT_EQ(sa.largest_overlap_m, sb.largest_overlap_m);
    // Something was written (two unchanged copies would compare equal too).
    EXPECT_NE(a.buffers.force_j[a.share[q_first]].x, 0.0);
    EXPECT_NE(a.store.torque[a.owner[q_first]].y, 0.0);
    EXPECT_GT(sa.contacts, 0);
  }
#endif
}

}  // namespace
}  // namespace mixstress
