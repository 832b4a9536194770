// Capsule (rod) contact geometry against brute force: segment-segment
// distances against a dense sampling of one axis with the exact distance to
// the other (convex along the axis, refined by ternary search), the
// parallel two-point regime and its hysteresis and slot identities, the
// wall pieces against a dense sampling of the axis, a = 0 against the sphere
// kernels to the bit, and the inertia against a quadrature of discs.
#include <gtest/gtest.h>

#include "host/random.hpp"
#include "kernels/capsule_walls.hpp"
#include "kernels/sphere_contact.hpp"

namespace mixstress {
namespace {

using V = Vec3<double>;

V random_unit(SplitMix64& rng) {
  for (;;) {
    const V v{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double n2 = norm2(v);
    if (n2 > 0.01 && n2 <= 1) return (1 / std::sqrt(n2)) * v;
  }
}

// Distance from p to the segment c + t e, |t| <= a (exact: a clamped
// projection).
double point_segment(V p, V c, V e, double a) {
  const double t = std::clamp(dot(p - c, e), -a, a);
  return norm(p - (c + t * e));
}

// Minimum over s in [lo, hi] of g by dense sampling, then a ternary search
// in the bracket of the best sample (exact where g is unimodal there).
template <class G>
double sampled_minimum(const G& g, double lo, double hi, int n, double* s_min = nullptr) {
  int kb = 0;
  double best = g(lo);
  for (int k = 1; k <= n; ++k) {
    const double v = g(lo + (hi - lo) * k / n);
    if (v < best) best = v, kb = k;
  }
  double l = lo + (hi - lo) * std::max(kb - 1, 0) / n, h = lo + (hi - lo) * std::min(kb + 1, n) / n;
  for (int it = 0; it < 200; ++it) {
    const double m1 = l + (h - l) / 3, m2 = h - (h - l) / 3;
    if (g(m1) <= g(m2)) h = m2;
    else l = m1;
  }
  double s = kb * (hi - lo) / n + lo;
  if (g(0.5 * (l + h)) < best) best = g(0.5 * (l + h)), s = 0.5 * (l + h);
  if (s_min) *s_min = s;
  return best;
}

struct Rod {
  V c, e;
  double a, r;
};

double segment_distance(const Rod& i, const Rod& j) {
  return sampled_minimum([&](double s) { return point_segment(i.c + s * i.e, j.c, j.e, j.a); }, -i.a, i.a, 4000);
}

const ParallelTolerance<double> kNever{0, 0};  // the single-point regime only
const ParallelTolerance<double> kTol{1e-12, 4e-12};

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
template <class F>
double deepest(const CapsuleWallContacts<double>& c, const F& f, const Rod& rod, double tol) {
  double best = -1e300;
  int present = 0;
  for (int k = 0; k < 2; ++k) {
    if (!c.present[k]) continue;
    ++present;
    EXPECT_LE(std::abs(c.s[k]), rod.a);
    EXPECT_NEAR(c.overlap[k], rod.r - f(c.s[k]), tol);
    const V p = rod.c + c.s[k] * rod.e;
    EXPECT_NEAR(norm(c.point[k] - (p - (rod.r - 0.5 * c.overlap[k]) * c.normal[k])), 0, tol);
    best = std::max(best, c.overlap[k]);
  }
  EXPECT_EQ(present, c.count);
  return best;
}

Rod random_rod(SplitMix64& rng, V lo, V hi, double scale) {
  return {V{rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y), rng.uniform(lo.z, hi.z)}, random_unit(rng), scale * rng.uniform(0, 4),
          scale * 0.5};
}

TEST(CapsuleWalls, PlaneAndVesselMatchBruteForce) {
  for (double scale : {1.0, 1e-3}) {
    SplitMix64 rng(3);
    const PlaneWall<double> plane{V{0, 0, 0.1 * scale}, (1 / std::sqrt(3.0)) * V{1, 1, 1}};
    const CylinderInsideWall<double> vessel{20 * scale};
    for (int n = 0; n < 300; ++n) {
      const Rod rod = random_rod(rng, scale * V{-3, -3, -3}, scale * V{3, 3, 3}, scale);
      const auto fp = [&](double s) { return dot(rod.c + s * rod.e - plane.point, plane.normal); };
      const CapsuleWallContacts<double> cp = capsule_wall(plane, rod.c, rod.e, rod.a, rod.r);
      ASSERT_EQ(cp.count, 2);
      EXPECT_EQ(cp.s[0], -rod.a);
      EXPECT_EQ(cp.s[1], rod.a);
      EXPECT_NEAR(deepest(cp, fp, rod, 1e-14 * scale), rod.r - sampled_minimum(fp, -rod.a, rod.a, 2000), 1e-14 * scale);

      const Rod rv = random_rod(rng, scale * V{-19, -19, 0}, scale * V{19, 19, 1}, scale);
      const auto fv = [&](double s) {
        const V p = rv.c + s * rv.e;
        return vessel.radius - std::hypot(p.x, p.y);
      };
      const CapsuleWallContacts<double> cv = capsule_wall(vessel, rv.c, rv.e, rv.a, rv.r);
      EXPECT_NEAR(deepest(cv, fv, rv, 1e-13 * scale), rv.r - sampled_minimum(fv, -rv.a, rv.a, 2000), 1e-13 * scale);
    }
    // A rod lying flat on the plane z = 0 and one across the vessel as a
    // chord: two points of equal overlap, at the ends.
    const PlaneWall<double> floor{V{0, 0, 0}, V{0, 0, 1}};
    const CapsuleWallContacts<double> c = capsule_wall(floor, scale * V{1, 2, 0.4}, V{1, 0, 0}, scale * 2, scale * 0.5);
    EXPECT_EQ(c.overlap[0], c.overlap[1]);
    EXPECT_NEAR(c.overlap[0], 0.1 * scale, 1e-15 * scale);
    const CapsuleWallContacts<double> cc = capsule_wall(vessel, scale * V{0, 19.8, 0}, V{1, 0, 0}, scale * 2, scale * 0.5);
    EXPECT_EQ(cc.overlap[0], cc.overlap[1]);
    EXPECT_GT(cc.overlap[0], 0);
    EXPECT_NEAR(cc.normal[0].x, -cc.normal[1].x, 1e-15);
  }
}

// A prism piece against a dense sampling of its signed distance along the
// axis (its own exactness: test_wall_geometry), for rods near it.
template <class Piece>
double check_prism(const Piece& w, V lo, V hi, double scale, int cases, int* two_points = nullptr) {
  SplitMix64 rng(29);
  double worst = 0;
  int touching = 0;
  for (int n = 0; n < cases; ++n) {
    const Rod rod = random_rod(rng, lo, hi, scale);
    const auto f = [&](double s) {
      V nn;
      return w.signed_distance(rod.c + s * rod.e, nn);
    };
    const CapsuleWallContacts<double> c = capsule_wall(w, rod.c, rod.e, rod.a, rod.r);
    const double ref = rod.r - sampled_minimum(f, -rod.a, rod.a, 20000);
    if (c.count == 0) {
      EXPECT_LT(ref, 0) << "case " << n;  // skipped only when it misses
      continue;
    }
    touching += ref > 0;
    if (two_points && c.count == 2) ++*two_points;
    const double d = deepest(c, f, rod, 1e-14 * scale);
    worst = std::max(worst, std::abs(d - ref) / scale);
    EXPECT_NEAR(d, ref, 1e-13 * scale) << "case " << n;
    if (c.count == 2) {
      EXPECT_LT(c.s[0], c.s[1]);
    }
  }
  EXPECT_GT(touching, cases / 10);
  return worst;
}

TEST(CapsuleWalls, PrismsMatchBruteForce) {
  for (double scale : {1.0, 1e-3}) {
    const double s = scale * 10;  // pieces of ~ ten rod radii
    const DiscPrism<double> hub = DiscPrism<double>::make(DiscShape<double>{0, 0, 0.8 * s}, 0, 1.5 * s);
    const RectanglePrism<double> blade = RectanglePrism<double>::make(RectangleShape<double>::make(0.4, 0.5 * s, 2 * s, 0.1 * s), 0, s);
    const ArcBandPrism<double> arc = ArcBandPrism<double>::make(ArcBandShape<double>{0, 0.2 * s, 1.5 * s, 0.12 * s, 2.5, 3.6}, 0, s);
    const double w_hub = check_prism(hub, V{-s, -s, -0.2 * s}, V{s, s, 1.7 * s}, scale, 600);
    const double w_blade = check_prism(blade, V{0, 0, -0.2 * s}, V{2 * s, 2 * s, 1.2 * s}, scale, 600);
    int arc_two = 0;
    const double w_arc = check_prism(arc, V{-1.5 * s, -1.6 * s, -0.2 * s}, V{1.5 * s, 0.3 * s, 1.2 * s}, scale, 1500, &arc_two);
    std::printf("scale %g: worst |overlap - brute force| / scale: hub %.3g, blade %.3g, arc band %.3g (%d with two points)\n", scale, w_hub,
                w_blade, w_arc, arc_two);
    // A rod as a chord inside the arc band's concave face touches at both
    // ends, like the vessel.
    const double rho = 1.5 * s - 0.12 * s - 0.45 * scale;  // axis 0.45 r inside the face... at its ends
    const double ang = 3.05, half = 2.5 * scale;
    const V mid{rho * std::sin(ang), 0.2 * s + rho * std::cos(ang), 0.5 * s};
    const V tangent{std::cos(ang), -std::sin(ang), 0};
    const V centre = mid - (rho - std::sqrt(rho * rho - half * half)) * V{std::sin(ang), std::cos(ang), 0};
    const CapsuleWallContacts<double> c = capsule_wall(arc, centre, tangent, half, 0.5 * scale);
    ASSERT_EQ(c.count, 2);
    EXPECT_EQ(c.s[0], -half);
    EXPECT_EQ(c.s[1], half);
    EXPECT_NEAR(c.overlap[0], c.overlap[1], 1e-12 * scale);
    EXPECT_GT(c.overlap[0], 0);
  }
}

// Rods lying on a face of a prism: two points at the ends of the part of
// the axis over the face (tilted or not), like the plane's; across a curved
// face the two coincide and share one point's weight.
TEST(CapsuleWalls, RodsLyingOnPrismFacesHaveTwoPoints) {
  for (double scale : {1.0, 1e-3}) {
    const double s = 10 * scale, r = 0.5 * scale, a = 2 * r, R = 0.8 * s, top = 1.5 * s;
    const DiscPrism<double> hub = DiscPrism<double>::make(DiscShape<double>{0, 0, R}, 0, top);
    const auto expect_ends = [&](const CapsuleWallContacts<double>& c, double s0, double s1, double tol, const char* what) {
      ASSERT_EQ(c.count, 2) << what;
      EXPECT_NEAR(c.s[0], s0, tol) << what;
      EXPECT_NEAR(c.s[1], s1, tol) << what;
      EXPECT_EQ(c.weight[0], line_contact_weight(c.s[1] - c.s[0], 2 * r)) << what;
    };
    // Flat on the top face.
    CapsuleWallContacts<double> c = capsule_wall(hub, V{0.1 * s, 0, top + 0.4 * r}, V{1, 0, 0}, a, r);
    expect_ends(c, -a, a, 0, "flat on top");
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(c.overlap[k], 0.6 * r, 1e-15 * s);
      EXPECT_EQ(c.normal[k], (V{0, 0, 1}));
    }
    EXPECT_EQ(c.weight[0], 1);
    // Tilted by 0.01 rad: still both ends, the plane's overlaps.
    const double t = 0.01;
    c = capsule_wall(hub, V{0.1 * s, 0, top + 0.4 * r}, V{std::cos(t), 0, std::sin(t)}, a, r);
    expect_ends(c, -a, a, 0, "tilted on top");
    EXPECT_NEAR(c.overlap[0], 0.6 * r + a * std::sin(t), 1e-15 * s);
    EXPECT_NEAR(c.overlap[1], 0.6 * r - a * std::sin(t), 1e-15 * s);
    // Overhanging the edge by a/2: the -e end and the edge.
    c = capsule_wall(hub, V{R - 0.5 * a, 0, top + 0.4 * r}, V{1, 0, 0}, a, r);
    expect_ends(c, -a, 0.5 * a, 1e-6 * scale, "over the edge");
    EXPECT_NEAR(c.overlap[1], 0.6 * r, 1e-12 * scale);
    // Upright along the curved side (along a generator): both ends.
    c = capsule_wall(hub, V{R + 0.6 * r, 0, 0.5 * top}, V{0, 0, 1}, a, r);
    expect_ends(c, -a, a, 0, "along the side");
    EXPECT_NEAR(c.overlap[0], 0.4 * r, 1e-15 * s);
    EXPECT_NEAR(c.overlap[1], 0.4 * r, 1e-15 * s);
    // Across the curved side: one point.
    c = capsule_wall(hub, V{R + 0.6 * r, 0.3 * a, 0.5 * top}, V{0, 1, 0}, a, r);
    ASSERT_EQ(c.count, 1);
    EXPECT_TRUE(c.present[0]);
    EXPECT_NEAR(c.s[0], -0.3 * a, 1e-6 * scale);
    EXPECT_NEAR(c.overlap[0], 0.4 * r, 1e-14 * s);
    EXPECT_EQ(c.weight[0], 1);
    // Flat on a blade's side face.
    const RectanglePrism<double> blade = RectanglePrism<double>::make(RectangleShape<double>::make(0, 0.2 * s, s, 0.1 * s), 0, s);
    c = capsule_wall(blade, V{0.5 * s, 0.1 * s + 0.5 * r, 0.5 * s}, V{std::cos(0.3), 0, std::sin(0.3)}, a, r);
    expect_ends(c, -a, a, 0, "on the blade face");
    EXPECT_NEAR(c.overlap[0], 0.5 * r, 1e-15 * s);
    // Flat on the arc band's top face, along the arc: both ends.
    const ArcBandPrism<double> arc = ArcBandPrism<double>::make(ArcBandShape<double>{0, 0.2 * s, 1.5 * s, 0.12 * s, 2.5, 3.6}, 0, s);
    const double ang = 3.05;
    c = capsule_wall(arc, V{1.5 * s * std::sin(ang), 0.2 * s + 1.5 * s * std::cos(ang), s + 0.4 * r}, V{std::cos(ang), -std::sin(ang), 0},
                     a, r);
    expect_ends(c, -a, a, 0, "on the arc band top");
    EXPECT_NEAR(c.overlap[0], 0.6 * r, 1e-15 * s);
  }
}

// a = 0: each wall piece's sphere contact, to the bit, where it touches.
TEST(CapsuleWalls, SpheresGiveTheSphereKernelsToTheBit) {
  const double s = 10e-3;
  const PlaneWall<double> plane{V{0, 0, 0}, V{0, 0, 1}};
  const CylinderInsideWall<double> vessel{s};
  const DiscPrism<double> hub = DiscPrism<double>::make(DiscShape<double>{0, 0, 0.3 * s}, 0, 0.5 * s);
  const RectanglePrism<double> blade = RectanglePrism<double>::make(RectangleShape<double>::make(0.4, 0.3 * s, s, 0.05 * s), 0, 0.4 * s);
  const ArcBandPrism<double> arc = ArcBandPrism<double>::make(ArcBandShape<double>{0, 0.02 * s, 0.6 * s, 0.05 * s, 2.5, 3.6}, 0, 0.4 * s);
  SplitMix64 rng(8);
  int touched[5] = {}, differ[5] = {};
  const auto same = [&](int idx, const auto& wall, V p, double r, V e) {
    V n;
    double ov;
    if (!wall.contact(p, r, n, ov)) return;
    ++touched[idx];
    const CapsuleWallContacts<double> c = capsule_wall(wall, p, e, 0.0, r);
    const int k = c.present[0] ? 0 : 1;
    differ[idx] += c.count != 1 || !c.present[k] || !(c.normal[k] == n) || c.overlap[k] != ov;
  };
  for (int n = 0; n < 20000; ++n) {
    const V p{rng.uniform(-s, s), rng.uniform(-s, s), rng.uniform(-0.1 * s, 0.6 * s)};
    const double r = rng.uniform(0.02 * s, 0.1 * s);
    const V e = random_unit(rng);
    same(0, plane, p, r, e);
    same(1, vessel, p, r, e);
    same(2, hub, p, r, e);
    same(3, blade, p, r, e);
    same(4, arc, p, r, e);
  }
  for (int w = 0; w < 5; ++w) {
    EXPECT_GT(touched[w], 100) << "piece " << w;
    EXPECT_EQ(differ[w], 0) << "piece " << w << " of " << touched[w];
  }
}

// The kernels in float (the GPU's type) agree with double to float's
// precision.
TEST(CapsuleWalls, FloatAgreesWithDouble) {
  SplitMix64 rng(41);
  const ParallelTolerance<float> tol_f{1e-10f, 4e-10f};
  const DiscPrism<double> hub = DiscPrism<double>::make(DiscShape<double>{0, 0, 8e-3}, 0, 15e-3);
  const DiscPrism<float> hub_f = DiscPrism<float>::make(DiscShape<float>{0, 0, 8e-3f}, 0, 15e-3f);
  double worst = 0;
  for (int n = 0; n < 200; ++n) {
    const Rod i = random_rod(rng, V{-3e-3, -3e-3, -3e-3}, V{3e-3, 3e-3, 3e-3}, 1e-3);
    const Rod j = random_rod(rng, V{-3e-3, -3e-3, -3e-3}, V{3e-3, 3e-3, 3e-3}, 1e-3);
    const CapsuleContacts<double> c = capsule_capsule(i.c, i.e, i.a, i.r, j.c, j.e, j.a, j.r, false, kTol);
    const CapsuleContacts<float> cf = capsule_capsule(cast<float>(i.c), cast<float>(i.e), float(i.a), float(i.r), cast<float>(j.c),
                                                      cast<float>(j.e), float(j.a), float(j.r), false, tol_f);
    ASSERT_EQ(c.count, cf.count);
    for (int k = 0; k < 2; ++k)
      if (c.present[k]) worst = std::max(worst, std::abs(c.overlap[k] - cf.overlap[k]));
    const Rod w = random_rod(rng, V{-10e-3, -10e-3, 0}, V{10e-3, 10e-3, 16e-3}, 1e-3);
    const CapsuleWallContacts<double> h = capsule_wall(hub, w.c, w.e, w.a, w.r);
    const CapsuleWallContacts<float> hf = capsule_wall(hub_f, cast<float>(w.c), cast<float>(w.e), float(w.a), float(w.r));
    double deep = -1, deep_f = -1;
    for (int k = 0; k < 2; ++k) {
      if (h.present[k]) deep = std::max(deep, h.overlap[k]);
      if (hf.present[k]) deep_f = std::max(deep_f, double(hf.overlap[k]));
    }
    if (h.count > 0 && hf.count > 0) worst = std::max(worst, std::abs(deep - deep_f));
  }
  std::printf("float vs double, worst |overlap difference| = %.3g m\n", worst);
  EXPECT_LT(worst, 1e-8);  // float rounding of mm coordinates: ~1e-9 m
}

// Inertia ------------------------------------------------------------------

// Mass and moments by slicing the capsule into discs along its axis
// (composite Simpson on the cylinder and each cap): a disc of radius q and
// thickness dz at height z has dm = rho pi q^2 dz, axial q^2/2 dm and
// across (q^2/4 + z^2) dm.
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
