// The box of rods (host/rod_box.hpp, scenarios/rod_box.cpp): the placement
// has no overlaps and keeps every rod inside the box (the exact capsule
// distance over all pairs); the bed's rod volume is N capsule volumes; the
// order parameters of sets whose values are known exactly (aligned,
// evenly spread in a plane) and of an isotropic sample within its
// statistical bound; and a small poured bed settles to a solid fraction and
// contact number inside their physical bands.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "host/rod_box.hpp"
#include "host/rod_simulation.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

using Model = SpringDashpotFriction;
const Vec3<double> kZ{0, 0, 1};

RodBoxSpec small_spec(double ar, std::size_t n) {
  RodBoxSpec s;
  s.rods = n;
  s.aspect_ratio = ar;
  s.diameter_m = 3e-3;
  return s;
}

// Every pair's surfaces at least the gap apart, every rod's surface at
// least the gap inside the walls and above the base, for short and long rods.
TEST(RodBox, PlacementHasNoOverlapsAndStaysInTheBox) {
  for (double ar : {1.0, 3.0, 6.0}) {
    const RodBoxSpec s = small_spec(ar, 300);
    double top = 0;
    const std::vector<RodPlacement> rods = place_rods(s, top);
    ASSERT_EQ(rods.size(), s.rods);
    const double L = rod_box_side(s), r = s.radius_m(), a = s.half_length_m(), gap = rod_box_gap_m(s);
    int close_pairs = 0, outside = 0;
    double lowest_gap = 1e9;
    for (std::size_t i = 0; i < rods.size(); ++i) {
      const Vec3<double> ei = rotate(rods[i].orientation, kZ);
      for (const Vec3<double> end : {rods[i].centre + a * ei, rods[i].centre - a * ei}) {
        const double lo = std::min({end.x, end.y, end.z, L - end.x, L - end.y, top - end.z});
        lowest_gap = std::min(lowest_gap, lo - r);
        outside += lo - r < gap * (1 - 1e-9);
      }
      for (std::size_t j = i + 1; j < rods.size(); ++j)
        close_pairs += capsules_within(rods[i].centre, ei, a, r, rods[j].centre, rotate(rods[j].orientation, kZ), a, r, gap * (1 - 1e-9));
    }
    std::printf(
        "AR %.0f: %zu rods in a box of %.2f mm, fill %.1f mm high; pairs closer than the gap %d, ends outside %d, least wall gap "
        "%.3g mm\n",
        ar, rods.size(), L * 1e3, top * 1e3, close_pairs, outside, lowest_gap * 1e3);
    EXPECT_EQ(close_pairs, 0);
    EXPECT_EQ(outside, 0);
  }
}

// The bed's rod volume is N x (pi r^2 2a + 4/3 pi r^3), whatever the
// orientations.
TEST(RodBox, RodVolumeIsNCapsules) {
  omp_set_num_threads(1);
  const RodBoxSpec s = small_spec(3, 150);
  RodSimulation<double, Model> sim(2);
  build_rod_box(sim, s);
  const RodBedMeasures m = measure_rod_bed(sim.particles, rod_box_side(s));
  const double r = s.radius_m(), a = s.half_length_m();
  const double closed_form = 150 * (M_PI * r * r * 2 * a + 4.0 / 3.0 * M_PI * r * r * r);
  EXPECT_NEAR(m.rod_volume_m3, closed_form, 1e-13 * closed_form);
  EXPECT_NEAR(closed_form / 150, M_PI * 0.0015 * 0.0015 * (0.006 + 0.002), 1e-15);  // a = 3 mm, r = 1.5 mm
}

// S and <P2(e_z)>: 1 and 1 all along z; 1 and -1/2 all along x; for axes
// evenly spread in the xy plane Q = diag(1/4, 1/4, -1/2), so S = 1/4 and
// <P2> = -1/2; the largest eigenvalue of a known symmetric matrix; and for
// 100,000 isotropic axes S and <P2> ~ 0: each element of Q has the standard
// deviation sqrt(1/5) / sqrt(N) = 1.4e-3 (var(3/2 e_i^2) = 9/4 (1/5 - 1/9)),
// so S < 0.01 (7 sigma) and |<P2>| < 0.007 (5 sigma).
TEST(RodBox, OrderParameters) {
  const std::vector<Vec3<double>> along_z(50, kZ), along_x(50, Vec3<double>{1, 0, 0});
  EXPECT_NEAR(orientation_order(along_z).nematic_S, 1, 1e-14);
  EXPECT_NEAR(orientation_order(along_z).vertical_P2, 1, 1e-14);
  EXPECT_NEAR(orientation_order(along_x).nematic_S, 1, 1e-14);
  EXPECT_NEAR(orientation_order(along_x).vertical_P2, -0.5, 1e-14);
  std::vector<Vec3<double>> planar;
  for (int k = 0; k < 36; ++k) planar.push_back({std::cos(k * M_PI / 18), std::sin(k * M_PI / 18), 0});
  EXPECT_NEAR(orientation_order(planar).nematic_S, 0.25, 1e-14);
  EXPECT_NEAR(orientation_order(planar).vertical_P2, -0.5, 1e-14);
  // Eigenvalues 4, 1, -2: diag(4, 1, -2) turned by 45 degrees about z, and a permutation of it.
  std::array<std::array<double, 3>, 3> m{{{2.5, 1.5, 0}, {1.5, 2.5, 0}, {0, 0, -2}}};
  EXPECT_NEAR(largest_eigenvalue(m), 4, 1e-13);
  m = {{{-2, 0, 0}, {0, 1, 0}, {0, 0, 4}}};
  EXPECT_NEAR(largest_eigenvalue(m), 4, 1e-13);
  SplitMix64 rng(7);
  std::vector<Vec3<double>> iso(100000);
  for (auto& e : iso) e = random_direction(rng);
  const OrientationOrder o = orientation_order(iso);
  std::printf("isotropic, 100,000 axes: S = %.4g, <P2(e_z)> = %.4g\n", o.nematic_S, o.vertical_P2);
  EXPECT_LT(o.nematic_S, 0.01);
  EXPECT_LT(std::abs(o.vertical_P2), 0.007);
  // The placement's orientations are isotropic too: 300 rods, S below
  // 7 sigma of 0.026.
  double top = 0;
  std::vector<Vec3<double>> placed;
  for (const RodPlacement& p : place_rods(small_spec(3, 300), top)) placed.push_back(rotate(p.orientation, kZ));
  EXPECT_LT(orientation_order(placed).nematic_S, 0.18);
}

// 150 rods of AR 3 with friction 0.3 poured and settled: the solid fraction
// (of the height 2 <z_centre>) within 0.3-0.75, and at least 3 contacts per
// rod (rods and walls). The band: random packings of spheres and of rods of
// AR 1-6 lie at 0.45-0.64 (loose to close random), a bed beside flat walls a
// little lower; above 0.74 (the densest sphere packing) the rods overlap
// or the height is wrong, below 0.3 the bed has not fallen. The count: a
// frictional bed at rest is near its isostatic number (4 for spheres);
// rattlers and a free top lower the mean, 3 allows for them.
TEST(RodBox, SmallBedSettlesIntoThePhysicalBand) {
  omp_set_num_threads(1);
  RodBoxSpec s = small_spec(3, 150);
  RodSimulation<double, Model> sim(2);
  const double top = build_rod_box(sim, s);
  sim.prepare();
  const RodSettleReport st = settle_rod_box(sim, top, 1e-10, 1.0, 1000);
  const RodBedMeasures m = measure_rod_bed(sim.particles, rod_box_side(s));
  const double n = double(sim.particles.size());
  const double z_pair = 2.0 * double(sim.pair_contacts) / n, z_wall = double(wall_contacts(sim)) / n;
  std::printf("150 rods AR 3, mu 0.3: settled at %.3f s (%s), fraction %.4f (top %.4f), contacts %.3f + %.3f walls, S %.3f, P2 %.3f\n",
              st.time_s, st.converged ? "converged" : "time cap", m.fraction_centroid, m.fraction_top, z_pair, z_wall, m.order.nematic_S,
              m.order.vertical_P2);
  EXPECT_TRUE(st.converged);
  EXPECT_GT(m.fraction_centroid, 0.3);
  EXPECT_LT(m.fraction_centroid, 0.75);
  EXPECT_LE(m.fraction_top, m.fraction_centroid * (1 + 1e-12));
  EXPECT_GE(z_pair + z_wall, 3.0);
  EXPECT_LT(sim.largest_overlap_m, 0.05 * s.radius_m());
}

}  // namespace
}  // namespace mixstress::testing
