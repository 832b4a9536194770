// Capsule (rod) contact geometry against brute force: segment-segment
// distances against a dense sampling of one axis with the exact distance to
// the other (convex along the axis, refined by ternary search), the
// parallel two-point regime and its hysteresis and slot identities, a = 0
// against the sphere formulas to the bit, and the inertia against a
// quadrature of discs.
#include <gtest/gtest.h>

#include "capsule_test_support.hpp"
#include "kernels/sphere_contact.hpp"

namespace mixstress {
namespace {

using namespace capsule_testing;

// The reported points are consistent: s in range, the normal along the
// offset of the closest points, the contact point in the middle of the
// overlap; returns the smallest distance of the present points.
double check_points(const CapsuleContacts<double>& c, const Rod& i, const Rod& j, double tol) {
  double dmin = 1e300;
  int present = 0;
  for (int k = 0; k < 2; ++k) {
    if (!c.present[k]) continue;
    ++present;
    EXPECT_LE(std::abs(c.s_i[k]), i.a);
    EXPECT_LE(std::abs(c.s_j[k]), j.a);
    const V pi = i.c + c.s_i[k] * i.e, pj = j.c + c.s_j[k] * j.e;
    const double dist = i.r + j.r - c.overlap[k];
    EXPECT_NEAR(norm(pi - pj), dist, tol);
    EXPECT_NEAR(norm(c.normal[k]), 1, 1e-14);
    if (dist > 1e-6 * (i.r + j.r)) {
      EXPECT_NEAR(norm(c.normal[k] - (1 / dist) * (pi - pj)), 0, 1e-9);
    }
    const V mid = pj + (j.r - 0.5 * c.overlap[k]) * c.normal[k];
    EXPECT_NEAR(norm(c.point[k] - mid), 0, tol);
    dmin = std::min(dmin, dist);
  }
  EXPECT_EQ(present, c.count);
  return dmin;
}

// Random pairs at unit and millimetre scale, the single-point regime: the
// distance is the brute-force minimum.
TEST(CapsuleGeometry, RandomPairsMatchBruteForce) {
  for (double scale : {1.0, 1e-3}) {
    SplitMix64 rng(11);
    double worst = 0;
    for (int n = 0; n < 400; ++n) {
      const Rod i{scale * V{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)}, random_unit(rng), scale * rng.uniform(0, 2),
                  scale * 0.5};
      const Rod j{scale * V{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)}, random_unit(rng), scale * rng.uniform(0, 2),
                  scale * 0.5};
      const CapsuleContacts<double> c = capsule_capsule(i.c, i.e, i.a, i.r, j.c, j.e, j.a, j.r, false, kNever);
      ASSERT_EQ(c.count, 1);
      const double d = check_points(c, i, j, 1e-14 * scale);
      const double ref = segment_distance(i, j);
      worst = std::max(worst, std::abs(d - ref) / scale);
      EXPECT_NEAR(d, ref, 1e-13 * scale) << "pair " << n;
    }
    std::printf("scale %g: random pairs, worst |distance - brute force| / scale = %.3g\n", scale, worst);
  }
}

// Special pairs in both regimes: parallel, nearly parallel (1e-9 rad),
// crossing, end to end, end to side. The smallest distance of the points is
// the brute-force minimum (the two parallel points are at it too).
TEST(CapsuleGeometry, SpecialPairsMatchBruteForce) {
  for (double scale : {1.0, 1e-3}) {
    const double a = 2 * scale, r = 0.5 * scale;
    const V x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
    const double th = 1e-9;
    const V tilted{std::cos(th), std::sin(th), 0}, tilted_z{std::cos(th), 0, std::sin(th)};
    struct Case {
      const char* name;
      Rod j;
    };
    const Case cases[] = {
        {"parallel side by side", {scale * V{0.7, 0.8, 0}, x, a, r}},
        {"antiparallel", {scale * V{-0.3, 0, 0.9}, -1.0 * x, 0.5 * a, r}},
        {"nearly parallel 1e-9 in plane", {scale * V{0.7, 0.8, 0}, tilted, a, r}},
        {"nearly parallel 1e-9 skew", {scale * V{0.7, 0.8, 0}, tilted_z, a, r}},
        {"nearly parallel, crossing at x = 1.4", {scale * V{0.7, -0.7 * th, 0}, tilted, a, r}},
        {"coincident axes", {scale * V{0.5, 0, 0}, x, a, r}},
        {"crossing at centres", {V{0, 0, 0}, y, a, r}},
        {"crossing off centre", {scale * V{0.3, 0, 0}, z, a, r}},
        {"end to end, gap", {scale * V{4.6, 0, 0}, x, a, r}},
        {"end to end, touching", {scale * V{4.0, 0, 0}, x, a, r}},
        {"end to end, -e side", {scale * V{-4.9, 0, 0}, -1.0 * x, a, r}},
        {"end to side", {scale * V{0.4, 2.7, 0}, y, a, r}},
        {"end to end, tilted", {scale * V{4.5, 0.2, 0}, V{std::cos(0.3), std::sin(0.3), 0}, a, r}},
    };
    const Rod i{V{0, 0, 0}, x, a, r};
    for (const Case& cs : cases) {
      for (ParallelTolerance<double> tol : {kNever, kTol}) {
        const CapsuleContacts<double> c = capsule_capsule(i.c, i.e, i.a, i.r, cs.j.c, cs.j.e, cs.j.a, cs.j.r, false, tol);
        const double d = check_points(c, i, cs.j, 1e-14 * scale);
        const double ref = segment_distance(i, cs.j);
        // Both points of the parallel regime are within the skew of the
        // axes (1e-9 rad over the interval) of the minimum.
        const double slack = c.count == 2 ? 2 * a * th : 0;
        EXPECT_NEAR(d, ref, 1e-13 * scale + slack) << cs.name << " tol " << tol.enter << " scale " << scale;
        for (int k = 0; k < 2; ++k)
          if (c.present[k]) {
            EXPECT_LE(i.r + cs.j.r - c.overlap[k], ref + 1e-13 * scale + 2 * slack) << cs.name;
            EXPECT_TRUE(is_finite(c.normal[k])) << cs.name;
          }
      }
    }
  }
}

// Distance 0 (axes crossing, or coincident): a unit normal, the full
// overlap, never a dropped point.
TEST(CapsuleGeometry, CrossingAxesHaveADefinedNormal) {
  const V x{1, 0, 0}, y{0, 1, 0};
  CapsuleContacts<double> c = capsule_capsule(V{0, 0, 0}, x, 1.0, 0.5, V{0, 0, 0}, y, 1.0, 0.25, false, kTol);
  ASSERT_EQ(c.count, 1);
  EXPECT_EQ(c.normal[0], (V{0, 0, 1}));  // e_i x e_j
  EXPECT_EQ(c.overlap[0], 0.75);
  c = capsule_capsule(V{0, 0, 0}, y, 1.0, 0.5, V{0, 0, 0}, x, 1.0, 0.25, false, kTol);
  EXPECT_EQ(c.normal[0], (V{0, 0, -1}));
  // Coincident parallel axes: a perpendicular to e_i, at both points.
  c = capsule_capsule(V{0, 0, 0}, x, 1.0, 0.5, V{0.5, 0, 0}, x, 1.0, 0.25, false, kTol);
  ASSERT_EQ(c.count, 2);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(norm(c.normal[k]), 1, 1e-15);
    EXPECT_EQ(dot(c.normal[k], x), 0);
    EXPECT_EQ(c.overlap[k], 0.75);
  }
  // Spheres (a = 0) at one centre: defined too.
  c = capsule_capsule(V{1, 2, 3}, x, 0.0, 0.5, V{1, 2, 3}, y, 0.0, 0.25, false, kTol);
  EXPECT_TRUE(is_finite(c.normal[0]));
}

// Parallel rods side by side: two points at the ends of the overlap of the
// projections, each at the lateral distance; sliding j along i keeps each
// end on its slot, and when the interval closes to an end-to-end touch the
// one point is in the slot of the end it came from.
TEST(CapsuleGeometry, ParallelRodsHaveTwoPointsAtTheIntervalEnds) {
  const V x{1, 0, 0};
  const double a = 1e-3, r = 0.5e-3, h = 0.9e-3;
  bool mode = false;
  for (int step = 0; step <= 30; ++step) {
    const double X = -2.4e-3 + 4.8e-3 * step / 30;  // centre of j along x
    const CapsuleContacts<double> c = capsule_capsule(V{0, 0, 0}, x, a, r, V{X, h, 0}, x, a, r, mode, kTol);
    mode = c.two_point_mode;
    EXPECT_TRUE(mode);
    const double lo = std::max(-a, X - a), hi = std::min(a, X + a);
    if (lo < hi) {
      ASSERT_EQ(c.count, 2) << X;
      EXPECT_EQ(c.s_i[0], lo);
      EXPECT_EQ(c.s_i[1], hi);
      for (int k = 0; k < 2; ++k) {
        EXPECT_NEAR(c.overlap[k], 2 * r - h, 1e-18);
        EXPECT_NEAR(c.normal[k].y, -1, 1e-15);
        EXPECT_NEAR(c.s_j[k], c.s_i[k] - X, 1e-18);
        EXPECT_NEAR(c.weight[k], 0.5 + 0.5 * std::min(1.0, (hi - lo) / (2 * r)), 1e-15);
      }
    } else {
      ASSERT_EQ(c.count, 1) << X;
      const int k = X > 0 ? 1 : 0;  // j beyond the owner's +e end: slot 1
      EXPECT_TRUE(c.present[k]);
      EXPECT_EQ(c.s_i[k], X > 0 ? a : -a);
      EXPECT_EQ(c.weight[k], 1);
    }
  }
  // Exactly end to end with lateral offset: the interval is one point.
  const CapsuleContacts<double> c = capsule_capsule(V{0, 0, 0}, x, a, r, V{2 * a, h, 0}, x, a, r, true, kTol);
  EXPECT_EQ(c.count, 1);
  EXPECT_TRUE(c.present[1]);
  EXPECT_EQ(c.s_i[1], a);
  EXPECT_EQ(c.s_j[1], -a);
}

// The regime is entered below `enter`, left above `leave`; in between the
// last step's mode holds.
TEST(CapsuleGeometry, ParallelRegimeHasHysteresis) {
  const double a = 1e-3, r = 0.5e-3;
  const ParallelTolerance<double> tol{1e-8, 4e-8};  // 1e-4 and 2e-4 rad
  const auto run = [&](double theta, bool was) {
    return capsule_capsule(V{0, 0, 0}, V{1, 0, 0}, a, r, V{0, 0.9e-3, 0}, V{std::cos(theta), 0, std::sin(theta)}, a, r, was, tol);
  };
  EXPECT_TRUE(run(0.9e-4, false).two_point_mode);
  EXPECT_EQ(run(0.9e-4, false).count, 2);
  EXPECT_FALSE(run(1.5e-4, false).two_point_mode);
  EXPECT_EQ(run(1.5e-4, false).count, 1);
  EXPECT_TRUE(run(1.5e-4, true).two_point_mode);
  EXPECT_EQ(run(1.5e-4, true).count, 2);
  EXPECT_FALSE(run(2.1e-4, true).two_point_mode);
  // A sweep up and back: the switch points differ.
  bool mode = false;
  double up = -1, down = -1;
  for (int k = 0; k <= 300; ++k) {
    const double th = 3e-4 * k / 300;
    const bool m = run(th, mode).two_point_mode;
    if (mode && !m && up < 0) up = th;
    mode = m;
  }
  for (int k = 300; k >= 0; --k) {
    const double th = 3e-4 * k / 300;
    const bool m = run(th, mode).two_point_mode;
    if (!mode && m && down < 0) down = th;
    mode = m;
  }
  EXPECT_NEAR(up, 2e-4, 2e-6);
  EXPECT_NEAR(down, 1e-4, 2e-6);
  // A tolerance for 10 % of a 1 um overlap on a 10 mm rod.
  const ParallelTolerance<double> t = parallel_tolerance_for(1e-6, 1e-2);
  EXPECT_NEAR(t.enter, 1e-10, 1e-24);
  EXPECT_EQ(t.leave, 4 * t.enter);
}

// The tangential springs at a change of the slot set: the total sum w xi
// is kept; an unchanged set keeps each spring.
TEST(CapsuleGeometry, SlotHistoryIsNeitherLostNorDoubled) {
  const auto total = [](const double w[2], const V xi[2]) { return w[0] * xi[0] + w[1] * xi[1]; };
  V xi[2] = {{1e-6, 2e-6, 0}, {0, 0, 0}};
  const double one0[2] = {1, 0}, one1[2] = {0, 1}, two[2] = {0.75, 0.75};
  const V t0 = total(one0, xi);
  carry_slot_history(one0, two, xi);  // one -> two
  EXPECT_NEAR(norm(total(two, xi) - t0), 0, 1e-22);
  EXPECT_EQ(xi[0], xi[1]);
  xi[1] = V{3e-6, 0, 0};  // the ends drift apart
  const V t1 = total(two, xi);
  const V kept[2] = {xi[0], xi[1]};
  carry_slot_history(two, two, xi);  // unchanged
  EXPECT_EQ(xi[0], kept[0]);
  EXPECT_EQ(xi[1], kept[1]);
  carry_slot_history(two, one1, xi);  // two -> one
  EXPECT_NEAR(norm(total(one1, xi) - t1), 0, 1e-22);
  EXPECT_EQ(xi[0], (V{0, 0, 0}));
  const V t2 = total(one1, xi);
  carry_slot_history(one1, one0, xi);  // the single point changes slot
  EXPECT_NEAR(norm(total(one0, xi) - t2), 0, 1e-22);
}

// a = 0 on both: the sphere-sphere normal and overlap, to the bit, whatever
// the (meaningless) axes and the regime.
TEST(CapsuleGeometry, SpheresGiveTheSphereFormulasToTheBit) {
  SplitMix64 rng(5);
  int differ = 0;
  for (int n = 0; n < 2000; ++n) {
    const V xi{rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(0, 0.1)};
    const V xj = xi + 1e-3 * V{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double ri = rng.uniform(0.2e-3, 1e-3), rj = rng.uniform(0.2e-3, 1e-3);
    const V ei = random_unit(rng), ej = n % 3 == 0 ? ei : random_unit(rng);
    const ContactGeometry<double> g = sphere_sphere_geometry(xi, ri, xj, rj);
    for (bool was : {false, true}) {
      const CapsuleContacts<double> c = capsule_capsule(xi, ei, 0.0, ri, xj, ej, 0.0, rj, was, kTol);
      ASSERT_EQ(c.count, 1);
      const int k = c.present[0] ? 0 : 1;
      differ += !(c.normal[k] == g.normal) || c.overlap[k] != g.overlap;
      EXPECT_NEAR(norm(c.point[k] - (xi + g.branch_i)), 0, 1e-16);
    }
  }
  EXPECT_EQ(differ, 0);
}

// Walls --------------------------------------------------------------------

// Largest overlap r - f of the present points, and each point's overlap is
// r - f at its s.
CapsuleInertia<double> sliced_inertia(double rho, double r, double a) {
  CapsuleInertia<double> in{0, 0, 0};
  const auto add = [&](double z0, double z1, auto q2_of) {
    const int n = 20000;
    const double h = (z1 - z0) / n;
    for (int k = 0; k <= n; ++k) {
      const double z = z0 + h * k, q2 = q2_of(z);
      const double wgt = (k == 0 || k == n ? 1 : (k % 2 ? 4 : 2)) * h / 3;
      const double dm = rho * M_PI * q2 * wgt;
      in.mass += dm;
      in.axial += 0.5 * q2 * dm;
      in.perp += (0.25 * q2 + z * z) * dm;
    }
  };
  add(-a, a, [&](double) { return r * r; });
  add(a, a + r, [&](double z) { return std::max(0.0, r * r - (z - a) * (z - a)); });
  add(-a - r, -a, [&](double z) { return std::max(0.0, r * r - (z + a) * (z + a)); });
  return in;
}

TEST(CapsuleInertiaTest, MatchesSlicedQuadratureAndTheSphere) {
  const double rho = 1300;
  for (double r : {0.5e-3, 1.0}) {
    for (double ar : {1.0, 1.5, 3.0, 10.0}) {
      const double a = (ar - 1) * r;  // AR = (2a + 2r) / 2r
      const CapsuleInertia<double> in = capsule_inertia(rho, r, a), ref = sliced_inertia(rho, r, a);
      EXPECT_NEAR(in.mass / ref.mass - 1, 0, 1e-12) << "AR " << ar;
      EXPECT_NEAR(in.axial / ref.axial - 1, 0, 1e-12) << "AR " << ar;
      EXPECT_NEAR(in.perp / ref.perp - 1, 0, 1e-12) << "AR " << ar;
    }
    const CapsuleInertia<double> sphere = capsule_inertia(rho, r, 0.0);
    const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
    EXPECT_NEAR(sphere.mass / m - 1, 0, 1e-15);
    EXPECT_NEAR(sphere.axial / (0.4 * m * r * r) - 1, 0, 1e-15);
    EXPECT_NEAR(sphere.perp / (0.4 * m * r * r) - 1, 0, 1e-15);
  }
}

}  // namespace
}  // namespace mixstress
