// Capsule (rod) against the wall pieces, against brute force: a dense
// sampling of the axis with each piece's exact distance, two points for a
// rod lying on a face, a = 0 against the sphere kernels to the bit, and
// float against double.
#include <gtest/gtest.h>

#include "capsule_test_support.hpp"
#include "kernels/sphere_contact.hpp"

namespace mixstress {
namespace {

using namespace capsule_testing;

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

// The searches that give up (golden_minimum past miss_level, support_end at
// adjacent numbers) change no contact: against the same pieces run to the
// end, every touching point is the same to the bit, and many rods near a
// piece that miss it are given up.
template <class Piece>
void check_giving_up(const Piece& w, V lo, V hi, double scale, int& given_up, int& touching) {
  SplitMix64 rng(77);
  for (int n = 0; n < 800; ++n) {
    const Rod rod = random_rod(rng, lo, hi, scale);
    const auto f = [&](double s) {
      V nn;
      return w.signed_distance(rod.c + s * rod.e, nn);
    };
    CapsuleWallContacts<double> full{};
    if (!capsule_misses(w, rod.c, rod.a, rod.r)) {
      double s = 0;
      if (rod.a > 0) golden_minimum(f, -rod.a, rod.a, s);
      support_slots(full, w, f, rod.c, rod.e, rod.a, rod.r, s);
    }
    const CapsuleWallContacts<double> c = capsule_wall(w, rod.c, rod.e, rod.a, rod.r);
    for (int k = 0; k < 2; ++k) {
      const bool on = c.present[k] && c.overlap[k] > 0, full_on = full.present[k] && full.overlap[k] > 0;
      ASSERT_EQ(on, full_on) << "case " << n << " slot " << k;
      if (!on) continue;
      ++touching;
      EXPECT_EQ(c.overlap[k], full.overlap[k]);
      EXPECT_EQ(c.s[k], full.s[k]);
      EXPECT_EQ(c.weight[k], full.weight[k]);
      EXPECT_EQ(norm2(c.point[k] - full.point[k]), 0);
      EXPECT_EQ(norm2(c.normal[k] - full.normal[k]), 0);
    }
    given_up += c.count == 0 && full.count > 0;
  }
}

TEST(CapsuleWalls, GivingUpChangesNoContact) {
  for (double scale : {1.0, 1e-3}) {
    const double s = scale * 10;
    const DiscPrism<double> hub = DiscPrism<double>::make(DiscShape<double>{0, 0, 0.8 * s}, 0, 1.5 * s);
    const RectanglePrism<double> blade = RectanglePrism<double>::make(RectangleShape<double>::make(0.4, 0.5 * s, 2 * s, 0.1 * s), 0, s);
    int given_up = 0, touching = 0;
    check_giving_up(hub, V{-s, -s, -0.2 * s}, V{s, s, 1.7 * s}, scale, given_up, touching);
    check_giving_up(blade, V{0, 0, -0.2 * s}, V{2 * s, 2 * s, 1.2 * s}, scale, given_up, touching);
    std::printf("scale %g: %d touching points the same, %d searches given up\n", scale, touching, given_up);
    EXPECT_GT(given_up, 100);
    EXPECT_GT(touching, 100);
  }
  // The bisection against 64 steps run to the end and then snapped, on
  // convex g = (s - m)^2 for random m, towards either side, with snaps
  // around the interval's half width sqrt(eps): the same end, to the bit.
  SplitMix64 rng(5);
  int snapped_early = 0;
  for (int n = 0; n < 4000; ++n) {
    const double m = rng.uniform(-1e-3, 1e-3), end = (n % 2 ? -1 : 1) * rng.uniform(1e-3, 4e-3), eps = 1e-12 * rng.uniform(0, 1);
    const double snap = 2e-6 * rng.uniform(0, 1);
    const auto f = [&](double x) { return (x - m) * (x - m); };
    double in = m, out = end;
    for (int it = 0; it < kBisectSteps; ++it) {
      const double mid = 0.5 * (in + out);
      if (f(mid) - f(m) <= eps) in = mid;
      else out = mid;
    }
    double full = f(end) - f(m) <= eps ? end : in;
    if (std::abs(full - m) <= snap) full = m;
    snapped_early += full == m;
    ASSERT_EQ(support_end(f, m, f(m), 0.0, end, eps, snap), full) << "case " << n;
  }
  EXPECT_GT(snapped_early, 400);
  EXPECT_LT(snapped_early, 3600);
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
}  // namespace
}  // namespace mixstress
