// Contact history across list rebuilds, with two contact points per pair
// (what rods lying side by side need): each point's tangential spring is
// kept under the key (partner, point index) through the stash, the sort's
// permutation and the rebuild, and no value is lost, doubled or moved to
// the other point of its pair. One point per pair keeps the keys of the
// earlier state files (the partner's id). A rod's touching point keeps its
// flag even with a zero spring; a sphere's flags follow the springs.
#include <gtest/gtest.h>
#include <omp.h>

#include <map>
#include <tuple>

#include "host/contact_lists.hpp"
#include "host/random.hpp"

namespace mixstress::testing {
namespace {

using Key = std::tuple<int, int, int>;  // owner id, partner id, point

// A value no two keys share and that is never zero.
Vec3<double> value_of(const Key& k) {
  const auto [a, b, c] = k;
  return {1e-6 * (a + 1), 1e-6 * (b + 1), 1e-9 * (c + 1)};
}

struct Bed {
  ParticleStore<double> particles;
  WallSet<double> walls;
  ContactLists<double, true> lists;
};

void fill(Bed& bed, int n, double box_m, int points, SplitMix64& rng) {
  for (int k = 0; k < n; ++k) {
    ParticleStore<double>::Record r;
    r.position = {rng.uniform(0, box_m), rng.uniform(0, box_m), rng.uniform(0, box_m)};
    r.radius = rng.uniform(0.4e-3, 0.6e-3);
    r.inv_mass = 1;
    r.inv_inertia = 1;
    bed.particles.push_back(r);
  }
  bed.walls.configure(bed.particles.size());
  bed.lists.configure({0, 0, 0}, {box_m, box_m, box_m}, 0.6e-3, 0.2e-3, 0.1e-3, 24, points);
  bed.lists.size_for(bed.particles, bed.particles.size());
}

void rebuild(Bed& bed) {
  bed.lists.sort(bed.particles, bed.walls);
  bed.lists.build(bed.particles, bed.walls, nullptr);
}

// f(slot of point k of near entry q, its key) for every point of the near
// entries closer than r_i + r_j (in contact, or nearly).
template <class F>
void for_each_close_point(Bed& bed, int points, F&& f) {
  const auto& near = bed.lists.near_list();
  const auto& p = bed.particles;
  for (std::int64_t q = 0; q < near.size(); ++q) {
    const int i = near.owner[q], j = near.partner[q];
    if (std::sqrt(norm2(p.position[i] - p.position[j])) >= p.radius[i] + p.radius[j]) continue;
    for (int k = 0; k < points; ++k) f(q * points + k, Key{p.id[i], p.id[j], k});
  }
}

// Sets the history of those points to value_of(its key), and returns them.
std::map<Key, Vec3<double>> set_history(Bed& bed, int points) {
  std::map<Key, Vec3<double>> set;
  auto& buffers = bed.lists.buffers();
  for_each_close_point(bed, points, [&](std::int64_t slot, const Key& key) {
    const auto [a, b, k] = key;
    if ((a + b + k) % 3 == 0) return;  // some points of a pair have none
    buffers.near_tangential[slot] = value_of(key);
    buffers.near_touching[slot] = 1;
    set[key] = value_of(key);
  });
  return set;
}

// What the near list holds now, by key.
std::map<Key, Vec3<double>> held_history(Bed& bed, int points) {
  std::map<Key, Vec3<double>> held;
  const auto& near = bed.lists.near_list();
  const auto& buffers = bed.lists.buffers();
  const auto& p = bed.particles;
  for (std::int64_t q = 0; q < near.size(); ++q)
    for (int k = 0; k < points; ++k) {
      const Vec3<double> h = buffers.near_tangential[q * points + k];
      const bool touching = buffers.near_touching[q * points + k];
      const bool has = h.x != 0 || h.y != 0 || h.z != 0;
      EXPECT_EQ(touching, has) << "a point is touching exactly where it has history";
      if (!has) continue;
      const Key key{p.id[near.owner[q]], p.id[near.partner[q]], k};
      EXPECT_EQ(held.count(key), 0u) << "a point's history is held once";
      held[key] = h;
    }
  return held;
}

class HistoryPoints : public ::testing::TestWithParam<int> {};

TEST_P(HistoryPoints, KeptPerPointThroughSortAndRebuild) {
  const int points = GetParam();
  for (int threads : {1, 3}) {
    omp_set_num_threads(threads);
    SplitMix64 rng(7 + threads);
    Bed bed;
    // 2000 particles: above the size at which the builds run in parallel.
    fill(bed, 2000, 0.012, points, rng);
    rebuild(bed);
    const auto set = set_history(bed, points);
    ASSERT_GT(set.size(), 1000u) << "the bed should have many contacts";
    // Move every particle by less than a tenth of the shell, so every pair
    // in contact stays near, and rebuild twice: the first sort permutes.
    for (auto& x : bed.particles.position) x = x + Vec3<double>{rng.uniform(-1e-5, 1e-5), rng.uniform(-1e-5, 1e-5), 0};
    rebuild(bed);
    rebuild(bed);
    const auto held = held_history(bed, points);
    EXPECT_EQ(held.size(), set.size()) << "threads " << threads;
    for (const auto& [key, h] : set) {
      const auto found = held.find(key);
      ASSERT_NE(found, held.end()) << "lost: owner " << std::get<0>(key) << " partner " << std::get<1>(key) << " point "
                                   << std::get<2>(key);
      EXPECT_EQ(found->second.x, h.x);
      EXPECT_EQ(found->second.y, h.y);
      EXPECT_EQ(found->second.z, h.z);
    }
    // The history's slot keys: partner id * points + point index.
    const auto& hist = bed.lists.history();
    std::size_t stashed = 0;
    for (std::size_t i = 0; i < bed.particles.size(); ++i)
      for (int s = 0; s < hist.count[i]; ++s) {
        const int key = hist.partner[i * hist.slots + s];
        EXPECT_TRUE(set.count({bed.particles.id[i], key / points, key % points})) << "slot key " << key;
        ++stashed;
      }
    EXPECT_EQ(stashed, set.size());
  }
}

// A touching point whose spring is zero (a frictionless contact's): with
// two points per pair (rods) it stays touching through the stash, the sort
// and the rebuild, the flag being the two-point regime's state; with one
// (spheres) it takes no slot and is not touching after the rebuild.
TEST_P(HistoryPoints, ZeroSpringTouchingKeptForRodsOnly) {
  const int points = GetParam();
  omp_set_num_threads(2);
  SplitMix64 rng(11);
  Bed bed;
  fill(bed, 2000, 0.012, points, rng);
  rebuild(bed);
  std::map<Key, int> flagged;
  auto& touch_buffers = bed.lists.buffers();
  for_each_close_point(bed, points, [&](std::int64_t slot, const Key& key) {
    const auto [a, b, k] = key;
    if (points == 2 && k != (a + b) % 2) return;  // one point of a pair, either
    touch_buffers.near_tangential[slot] = {0, 0, 0};
    touch_buffers.near_touching[slot] = 1;
    flagged[key] = 1;
  });
  ASSERT_GT(flagged.size(), 1000u);
  rebuild(bed);
  rebuild(bed);
  const auto& near = bed.lists.near_list();
  const auto& buffers = bed.lists.buffers();
  const auto& p = bed.particles;
  std::size_t touching = 0, wrongly = 0;
  for (std::int64_t q = 0; q < near.size(); ++q)
    for (int k = 0; k < points; ++k) {
      if (!buffers.near_touching[q * points + k]) continue;
      ++touching;
      if (!flagged.count({p.id[near.owner[q]], p.id[near.partner[q]], k})) ++wrongly;
      EXPECT_EQ(buffers.near_tangential[q * points + k].x, 0.0);
    }
  EXPECT_EQ(wrongly, 0u);
  std::size_t slots = 0;
  for (std::size_t i = 0; i < p.size(); ++i) slots += std::size_t(bed.lists.history().count[i]);
  if (points == 2) {
    EXPECT_EQ(touching, flagged.size());
    EXPECT_EQ(slots, flagged.size());
  } else {
    EXPECT_EQ(touching, 0u);
    EXPECT_EQ(slots, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(PointsPerPair, HistoryPoints, ::testing::Values(1, 2));

TEST(HistoryPoints, RefusesOtherCounts) {
  ContactLists<double, true> lists;
  EXPECT_THROW(lists.configure({0, 0, 0}, {1, 1, 1}, 0.1, 0.01, 0.001, 16, 3), InputError);
  EXPECT_THROW(lists.configure({0, 0, 0}, {1, 1, 1}, 0.1, 0.01, 0.001, 16, 0), InputError);
}

}  // namespace
}  // namespace mixstress::testing
