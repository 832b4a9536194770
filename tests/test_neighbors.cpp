// Neighbour search against brute force: the list holds exactly the pairs
// closer than r_i + r_j + skin, on random polydisperse configurations with
// particles placed on cell faces and on the domain boundary.
#include <gtest/gtest.h>

#include <set>

#include "host/openmp/cell_sort.hpp"
#include "host/openmp/neighbor_build.hpp"
#include "host/random.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

using Pair = std::pair<int, int>;

template <class Sim>
std::set<Pair> listed_pairs(const Sim& s) {
  std::set<Pair> out;
  const auto& nl = s.neighbor_list();
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    for (int e = nl.upper_offset[i]; e < nl.upper_offset[i + 1]; ++e) {
      const int j = nl.upper[e];
      const int a = s.particles.id[i], b = s.particles.id[j];
      EXPECT_LT(a, b) << "the owner of a pair must be its smaller id";
      out.insert({std::min(a, b), std::max(a, b)});
    }
  return out;
}

template <class Sim>
std::set<Pair> brute_force_pairs(const Sim& s, double extra) {
  std::set<Pair> out;
  const auto& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double reach = p.radius[i] + p.radius[j] + extra;
      if (norm2(p.position[i] - p.position[j]) < reach * reach) out.insert({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])});
    }
  return out;
}

class NeighborSearch : public ::testing::TestWithParam<int> {};

TEST_P(NeighborSearch, MatchesBruteForce) {
  // Three threads: the near list is built by thread ranges, with two seams.
  omp_set_num_threads(3);
  const std::uint64_t seed = static_cast<std::uint64_t>(GetParam());
  SplitMix64 rng(seed);
  const double L = 0.02;
  auto s = make_sim<double, SpringDashpot>(pair_params(1.2e5, 0.5), pair_params(1.2e5, 0.5), {0, 0, 0}, {L, L, 0.6 * L});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().skin_m = 0.3e-3;
  const double r_max = 1.0e-3;
  // The grid's cells: at least the largest diameter plus the skin, stretched
  // to fill the domain (checked against the simulation's grid below).
  const CellGrid<double> grid = CellGrid<double>::make({0, 0, 0}, {L, L, 0.6 * L}, 2 * r_max + 0.3e-3);
  const Vec3<double> cell{L / grid.nx, L / grid.ny, 0.6 * L / grid.nz};
  const auto on_face = [](double x, double size) { return std::floor(x / size) * size; };
  const int n = 1500;
  // One particle of the largest radius fixes the cell size.
  s.add_sphere({0.5 * L, 0.5 * L, 0.3 * L}, {0, 0, 0}, {0, 0, 0}, r_max, kDensity, 0);
  for (int k = 1; k < n; ++k) {
    const double r = rng.uniform(0.3e-3, r_max);  // polydisperse, ratio 3
    Vec3<double> x{rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, 0.6 * L)};
    const int kind = k % 10;
    if (kind == 1) x.x = on_face(x.x, cell.x);  // on a cell face
    if (kind == 5) x.y = on_face(x.y, cell.y);
    if (kind == 6) x.z = on_face(x.z, cell.z);
    if (kind == 7) x = {on_face(x.x, cell.x), on_face(x.y, cell.y), on_face(x.z, cell.z)};  // a cell corner
    if (kind == 2) x.y = 0;                                                                 // on the domain boundary
    if (kind == 3) x.z = 0.6 * L;
    if (kind == 4) x = {L, L, 0};  // a corner
    s.add_sphere(x, {0, 0, 0}, {0, 0, 0}, r, kDensity, 0);
  }
  s.prepare();
  ASSERT_EQ(s.cell_grid().nx, grid.nx);
  ASSERT_EQ(s.cell_grid().ny, grid.ny);
  ASSERT_EQ(s.cell_grid().nz, grid.nz);
  ASSERT_GT(cell.x, 2 * r_max + 0.3e-3 + 1e-6) << "the faces should be those of stretched cells, not multiples of the minimum";
  const auto listed = listed_pairs(s);
  const auto brute = brute_force_pairs(s, s.skin());
  EXPECT_EQ(listed.size(), brute.size());
  EXPECT_TRUE(listed == brute);
  std::printf("seed %d: %zu pairs listed, %zu by brute force\n", GetParam(), listed.size(), brute.size());

  // Contacts (overlaps) are a subset, and pair_forces counted exactly them.
  const auto touching = brute_force_pairs(s, 0.0);
  EXPECT_EQ(static_cast<std::int64_t>(touching.size()), s.pair_contacts);
  for (const auto& pr : touching) EXPECT_TRUE(listed.count(pr)) << pr.first << "-" << pr.second;

  // The near list holds exactly the pairs closer than r_i + r_j + shell, in
  // its owner rows and (the same set) in its partner rows.
  const auto& near = s.near_list();
  const auto& nl = s.neighbor_list();
  std::set<Pair> near_owned, near_received;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    for (int q = near.upper_offset[i]; q < near.upper_offset[i + 1]; ++q) {
      EXPECT_EQ(near.owner[q], int(i));
      EXPECT_EQ(near.partner[q], nl.upper[near.entry[q]]);
      // Its share goes to the partner's row, at the slot of this entry.
      const int k = near.share[q];
      EXPECT_EQ(near.lower_owner[k], near.partner[q]);
      EXPECT_EQ(nl.lower[near.lower[k]], near.entry[q]);
      const int a = s.particles.id[i], b = s.particles.id[near.partner[q]];
      near_owned.insert({std::min(a, b), std::max(a, b)});
    }
    for (int q = near.lower_offset[i]; q < near.lower_offset[i + 1]; ++q) {
      EXPECT_EQ(near.lower_owner[q], int(i));
      const int e = nl.lower[near.lower[q]];
      const int a = s.particles.id[i], b = s.particles.id[nl.owner[e]];
      near_received.insert({std::min(a, b), std::max(a, b)});
    }
  }
  const auto near_brute = brute_force_pairs(s, s.near_shell());
  EXPECT_GT(near_brute.size(), touching.size());
  EXPECT_LT(near_brute.size(), brute.size());
  EXPECT_TRUE(near_owned == near_brute);
  EXPECT_TRUE(near_received == near_brute);
}

INSTANTIATE_TEST_SUITE_P(Seeds, NeighborSearch, ::testing::Values(1, 2, 3, 4));

// Rows too narrow for a particle's candidates are listed again, wider: a
// build whose rows start one place wide (three threads, the particles in
// cell order) gives exactly the list of a build at the default width, and
// the pairs closer than r_i + r_j + skin by brute force.
TEST(NeighborSearch, NarrowRowsAreWidenedAndListedAgain) {
  omp_set_num_threads(3);
  SplitMix64 rng(7);
  const double L = 0.012, skin = 0.2e-3, r_max = 0.6e-3;
  const int n = 1500;  // above kParallelMinParticles: the threads' loops
  std::vector<Vec3<double>> x0(n);
  std::vector<double> r0(n);
  for (int k = 0; k < n; ++k) {
    x0[k] = {rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, L)};
    r0[k] = rng.uniform(0.3e-3, r_max);
  }
  const CellGrid<double> grid = CellGrid<double>::make({0, 0, 0}, {L, L, L}, 2 * r_max + skin);
  CellSort sort;
  sort_cells(sort, grid, x0);
  std::vector<Vec3<double>> x(n);
  std::vector<double> r(n);
  std::vector<std::int32_t> id(n);
  for (int k = 0; k < n; ++k) {
    x[k] = x0[sort.order[k]];
    r[k] = r0[sort.order[k]];
    id[k] = sort.order[k];
  }
  NeighborList wide, narrow;
  narrow.width = 1;
  build_neighbor_list(wide, grid, sort, x, r, id, skin);
  build_neighbor_list(narrow, grid, sort, x, r, id, skin);
  EXPECT_GT(narrow.width, 1);
  EXPECT_EQ(narrow.upper_offset, wide.upper_offset);
  EXPECT_EQ(narrow.upper, wide.upper);
  EXPECT_EQ(narrow.owner, wide.owner);
  EXPECT_EQ(narrow.lower_offset, wide.lower_offset);
  EXPECT_EQ(narrow.lower, wide.lower);
  EXPECT_EQ(narrow.lower_slot, wide.lower_slot);
  EXPECT_EQ(narrow.lower_owner, wide.lower_owner);
  std::set<Pair> listed, brute;
  for (int i = 0; i < n; ++i)
    for (int e = narrow.upper_offset[i]; e < narrow.upper_offset[i + 1]; ++e) listed.insert({id[i], id[narrow.upper[e]]});
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double reach = r[i] + r[j] + skin;
      if (norm2(x[i] - x[j]) < reach * reach) brute.insert({std::min(id[i], id[j]), std::max(id[i], id[j])});
    }
  EXPECT_GT(brute.size(), 1000u);
  EXPECT_TRUE(listed == brute);
  // Rows that start exactly as wide as the widest row needs, and one place
  // either side: the same list. A row holds width - 1 entries (its last
  // place takes the writes of the candidates after it), so at exactly the
  // need the widest row is listed again; were it kept, its last entry would
  // be a later candidate's and the pair listed on one side only.
  int need = 0;
  for (int i = 0; i < n; ++i) need = std::max({need, int(wide.count_upper[i]), int(wide.count_lower[i])});
  for (int w : {need - 1, need, need + 1}) {
    NeighborList exact;
    exact.width = w;
    build_neighbor_list(exact, grid, sort, x, r, id, skin);
    EXPECT_EQ(exact.upper, wide.upper) << "rows starting " << w << " wide (the widest needs " << need << ")";
    EXPECT_EQ(exact.lower, wide.lower) << "rows starting " << w << " wide";
    EXPECT_EQ(exact.lower_owner, wide.lower_owner) << "rows starting " << w << " wide";
  }
}

// Within the skin the list stays valid: after moving every particle by less
// than half the skin (no rebuild), every overlapping pair is still listed.
TEST(NeighborSearch, ListStaysValidWithinHalfSkin) {
  omp_set_num_threads(1);
  SplitMix64 rng(99);
  const double L = 0.015;
  auto s = make_sim<double, SpringDashpot>(pair_params(1.2e5, 0.5), pair_params(1.2e5, 0.5), {-0.001, -0.001, -0.001},
                                           {L + 0.001, L + 0.001, L + 0.001});
  s.edit_settings().skin_m = 0.2e-3;
  for (int k = 0; k < 1000; ++k)
    s.add_sphere({rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, L)}, {0, 0, 0}, {0, 0, 0}, rng.uniform(0.4e-3, 0.8e-3), kDensity, 0);
  s.prepare();
  const auto listed = listed_pairs(s);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const double a = rng.uniform(0, 2 * M_PI), b = std::acos(rng.uniform(-1, 1));
    const double d = 0.499 * s.skin();
    s.particles.position[i] += Vec3<double>{d * std::sin(b) * std::cos(a), d * std::sin(b) * std::sin(a), d * std::cos(b)};
  }
  const auto touching = brute_force_pairs(s, 0.0);
  EXPECT_GT(touching.size(), 100u);
  for (const auto& pr : touching) EXPECT_TRUE(listed.count(pr)) << pr.first << "-" << pr.second;
}

// During a run the lists are rebuilt before any particle can have closed a
// gap the skin left out: a gas of fast spheres in a closed box (fixed walls,
// so only the particles' travel triggers rebuilds), every contact found by
// brute force is the pass's, step after step.
TEST(NeighborSearch, RebuildsKeepEveryContactDuringARun) {
  omp_set_num_threads(2);
  auto s = gas_box<SpringDashpot>();
  s.prepare();
  std::int64_t checked = 0, contacts = 0;
  for (int k = 1; k <= 3000; ++k) {
    s.step();
    if (k % 10) continue;
    const auto touching = brute_force_pairs(s, 0.0);
    ASSERT_EQ(static_cast<std::int64_t>(touching.size()), s.pair_contacts) << "step " << k;
    contacts += s.pair_contacts;
    ++checked;
  }
  std::printf("%zu spheres, %lld neighbour builds, %lld contacts over %lld checks\n", s.particles.size(),
              static_cast<long long>(s.neighbor_list().builds), static_cast<long long>(contacts), static_cast<long long>(checked));
  EXPECT_GT(s.neighbor_list().builds, 10);  // the particles' travel did trigger rebuilds
  EXPECT_GT(contacts, 1000);
}

// A block whose near entries exceed one round of the pair pass (a crowded
// cluster: every pair overlaps), so the pass takes them in several rounds
// (and the gather its touching partner slots likewise):
// every contact is counted once, and each particle's force (at rest: the
// normal springs only) equals the brute-force sum k_n overlap n. In float
// too (16 lanes per vector, so other padding past the count).
template <class T>
void crowded_block_matches_brute_force(double tolerance) {
  omp_set_num_threads(2);
  SplitMix64 rng(7);
  const double kn = 1.2e5;
  auto s = make_sim<T, SpringDashpotFrictionRolling>(pair_params(kn, 0.5, 0.5, 0.1), pair_params(kn, 0.5, 0.5, 0.1), {-0.01, -0.01, -0.01},
                                                     {0.01, 0.01, 0.01});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  for (int k = 0; k < 160; ++k) {
    Vec3<double> x;
    do x = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    while (norm2(x) > 1);
    s.add_sphere(0.7e-3 * x, {0, 0, 0}, {0, 0, 0}, rng.uniform(0.75e-3, 1.0e-3), kDensity, 0);
  }
  s.prepare();
  const auto& near = s.near_list();
  ASSERT_GT(near.upper_offset[kPairBlock] - near.upper_offset[0], 2 * kLaneChunk) << "the first block must need several rounds";
  ASSERT_GT(near.lower_offset[kPairBlock] - near.lower_offset[0], 2 * kGatherRound) << "and so must its gather";
  const auto& p = s.particles;
  EXPECT_EQ(static_cast<std::int64_t>(brute_force_pairs(s, 0.0).size()), s.pair_contacts);
  double worst = 0, largest = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3<double> f{0, 0, 0};
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (j == i) continue;
      const Vec3<double> d{double(p.position[i].x) - p.position[j].x, double(p.position[i].y) - p.position[j].y,
                           double(p.position[i].z) - p.position[j].z};
      const double dist = std::sqrt(norm2(d)), overlap = double(p.radius[i]) + p.radius[j] - dist;
      if (overlap > 0) f += (kn * overlap / dist) * d;
    }
    const Vec3<double> got{p.force[i].x, p.force[i].y, p.force[i].z};
    worst = std::max(worst, std::sqrt(norm2(got - f)));
    largest = std::max(largest, std::sqrt(norm2(f)));
    const Vec3<double> torque{p.torque[i].x, p.torque[i].y, p.torque[i].z};
    EXPECT_LT(std::sqrt(norm2(torque)), tolerance * std::sqrt(norm2(f)) * p.radius[i]) << "at rest: no tangential or rolling torque";
  }
  std::printf("%s: %lld contacts, largest force %.4g N, largest difference from brute force %.3g N\n", sizeof(T) == 8 ? "double" : "float",
              static_cast<long long>(s.pair_contacts), largest, worst);
  EXPECT_LT(worst, tolerance * largest);
}

TEST(NeighborSearch, PairForcesOfACrowdedBlockMatchBruteForce) { crowded_block_matches_brute_force<double>(1e-9); }
TEST(NeighborSearch, PairForcesOfACrowdedBlockMatchBruteForceInFloat) { crowded_block_matches_brute_force<float>(1e-5); }

}  // namespace
}  // namespace mixstress::testing
