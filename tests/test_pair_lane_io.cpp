// The pair pass's AVX-512 moves into and out of its lanes (double) against
// the portable loops they stand in for: the same lanes from the same listed
// contacts, and the same bits of every partner share, spring and owner sum
// afterwards, for counts that are and are not whole vectors; and the
// round's deepest overlap (lanes_max) against the plain maximum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include "random_near_entries.hpp"
#include "../kernels/pair_lane_io.hpp"

namespace mixstress {
namespace {

struct Scene {
  ParticleStore<double> store;
  std::vector<std::int32_t> owner, partner, share, listed;
  PairBuffers<double> buffers;
};

[[maybe_unused]] Scene random_scene(int n, int entries, int count, unsigned seed) {
  Scene s;
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < n; ++i) s.store.push_back(random_particle(g));
  random_near_entries(n, entries, g, s.owner, s.partner, s.share);
  std::vector<std::int32_t> all(entries);
  std::iota(all.begin(), all.end(), 0);
  std::shuffle(all.begin(), all.end(), g);
  s.listed.assign(all.begin(), all.begin() + count);
  std::sort(s.listed.begin(), s.listed.end());
  if (count > 0 && s.listed.back() != entries - 1) s.listed.back() = entries - 1;
  s.listed.resize(std::size_t(count) + 16, 0);
  auto& b = s.buffers;
  b.force_j.assign(entries, {0, 0, 0});
  b.torque_j.assign(entries, {0, 0, 0});
  b.share_touching.assign(entries, 0);
  b.near_touching.assign(entries, 0);
  b.near_tangential.resize(entries);
  for (auto& h : b.near_tangential) h = {1e-5 * u(g), 1e-5 * u(g), 1e-5 * u(g)};
  return s;
}

template <bool Simd>
[[maybe_unused]] void run_io(Scene& s, LaneStorage<double>& storage, std::vector<Vec3<double>>& acc_f, std::vector<Vec3<double>>& acc_t) {
  const ParticleView<double> p = view(s.store);
  const PairView<double> buf = view(s.buffers);
  const std::int64_t count = static_cast<std::int64_t>(s.listed.size()) - 16;
  const PairRound round{s.owner.data(), s.partner.data(), s.share.data(), s.listed.data(), count};
  const ContactLanes<double> l = storage.lanes();
  copy_to_lanes<true, Simd>(p, buf, round, 3, l);
  // The law's outputs: a fixed function of the lane, so both runs write the same.
  for (std::int64_t k = 0; k < count; ++k) {
    const double x = double(k) * 1e-3 + 0.25;
    l.fx()[k] = x;
    l.fy()[k] = -x;
    l.fz()[k] = 2 * x;
    l.tix()[k] = 3 * x;
    l.tiy()[k] = x * x;
    l.tiz()[k] = -0.5 * x;
    l.tjx()[k] = -3 * x;
    l.tjy()[k] = 7 * x;
    l.tjz()[k] = x / 3;
    l.hx()[k] = 1e-6 * x;
    l.hy()[k] = -2e-6 * x;
    l.hz()[k] = 4e-6 * x;
  }
  write_shares<true, Simd>(buf, round, l, 0, acc_f.data(), acc_t.data());
}

[[maybe_unused]] bool same_bits(const std::vector<Vec3<double>>& a, const std::vector<Vec3<double>>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3<double>)) == 0;
}

TEST(PairLaneIo, VectorPathGivesThePortableBits) {
#ifndef MIXSTRESS_AVX512
  GTEST_SKIP() << "built without AVX-512: only the portable loops exist";
#else
  const int n = 300, entries = 500;
  for (int count : {0, 1, 7, 8, 9, 63, 64, 200}) {
    Scene a = random_scene(n, entries, count, 11u + unsigned(count)), b = a;
    LaneStorage<double> la, lb;
    std::vector<Vec3<double>> fa(n, Vec3<double>{0, 0, 0}), ta = fa, fb = fa, tb = fa;
    run_io<true>(a, la, fa, ta);
    run_io<false>(b, lb, fb, tb);
    const ContactLanes<double> va = la.lanes(), vb = lb.lanes();
    // Inputs, fields 0..18, and the index fields.
    for (int f = 0; f <= 18; ++f)
      for (int k = 0; k < count; ++k)
        ASSERT_EQ(std::memcmp(va.real + f * kLaneStride + k, vb.real + f * kLaneStride + k, sizeof(double)), 0)
            << "count " << count << " field " << f << " lane " << k;
    for (int k = 0; k < count; ++k) {
      EXPECT_EQ(va.owner()[k], vb.owner()[k]);
      EXPECT_EQ(va.share()[k], vb.share()[k]);
      EXPECT_EQ(va.pair_constants()[k], vb.pair_constants()[k]);
    }
    // The vector path's lanes past the count, up to a whole vector, repeat
    // the last contact (finite data for the law).
    for (std::int64_t k = count; k < whole_vectors<double>(count); ++k)
      EXPECT_EQ(va.dx()[k], va.dx()[count - 1]) << "count " << count << " lane " << k;
    EXPECT_TRUE(same_bits(a.buffers.force_j, b.buffers.force_j)) << "count " << count;
    EXPECT_TRUE(same_bits(a.buffers.torque_j, b.buffers.torque_j)) << "count " << count;
    EXPECT_TRUE(same_bits(a.buffers.near_tangential, b.buffers.near_tangential)) << "count " << count;
    EXPECT_TRUE(same_bits(fa, fb)) << "count " << count;
    EXPECT_TRUE(same_bits(ta, tb)) << "count " << count;
    // Something was written (a test that compares two unchanged copies cannot fail).
    if (count > 0) {
      EXPECT_NE(a.buffers.force_j[a.share[a.listed[0]]].x, 0.0);
      EXPECT_NE(fa[a.owner[a.listed[0]]].x, 0.0);
    }
  }
#endif
}

// The deepest overlap of a round (lanes_max) wherever it lies among the
// listed lanes, for counts that are and are not whole vectors or multiples
// of its four chains. The lanes up to whole vectors hold copies of the last
// listed one, as copy_to_lanes leaves them; lanes beyond are never read.
template <class T>
void check_lanes_max() {
  std::mt19937 g(5);
  std::uniform_real_distribution<T> u(0, T(1e-5));
  for (std::int64_t count = 1; count <= 40; ++count) {
    for (std::int64_t at = 0; at < count; ++at) {
      std::vector<T> v(std::size_t(kLaneStride), T(1e30));
      for (std::int64_t k = 0; k < count; ++k) v[k] = u(g);
      v[at] = T(2e-5);
      for (std::int64_t k = count; k < whole_vectors<T>(count); ++k) v[k] = v[count - 1];
      ASSERT_EQ(lanes_max(v.data(), count, T(0)), T(2e-5)) << "count " << count << ", largest at " << at;
    }
    std::vector<T> v(std::size_t(kLaneStride), T(1e-6));
    EXPECT_EQ(lanes_max(v.data(), count, T(3e-6)), T(3e-6));  // the running maximum passed in stays
  }
}

TEST(PairLaneIo, LanesMaxFindsTheDeepestContactOfARound) {
  check_lanes_max<double>();
  check_lanes_max<float>();
}

}  // namespace
}  // namespace mixstress
