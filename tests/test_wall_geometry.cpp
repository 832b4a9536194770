// Analytic wall pieces against brute force: the closest point of each 2D
// shape against a dense sampling of its boundary, the extrusion against hand
// cases, and the retreat-curve blade against the spec's construction.
#include <gtest/gtest.h>

#include "host/bed_fill.hpp"
#include "host/mixer_scene.hpp"
#include "host/random.hpp"

namespace mixstress {
namespace {

// Dense boundary samples of a shape; distance from q to the nearest sample.
double sampled_distance(const std::vector<std::pair<double, double>>& boundary, double qx, double qy) {
  double best = 1e9;
  for (const auto& [x, y] : boundary) best = std::min(best, std::hypot(qx - x, qy - y));
  return best;
}

template <class Shape, class Inside>
void check_shape(const Shape& shape, const std::vector<std::pair<double, double>>& boundary, Inside inside, double lo, double hi,
                 double tol) {
  SplitMix64 rng(17);
  int n_in = 0, n_out = 0;
  for (int k = 0; k < 3000; ++k) {
    const double qx = rng.uniform(lo, hi), qy = rng.uniform(lo, hi);
    const Closest2D<double> c = shape.closest(qx, qy);
    const double ref = sampled_distance(boundary, qx, qy);
    ASSERT_EQ(c.inside, inside(qx, qy)) << "at (" << qx << ", " << qy << ")";
    if (c.inside) {
      ++n_in;
      EXPECT_NEAR(c.depth, ref, tol) << "depth at (" << qx << ", " << qy << ")";
      // Moving out along the normal by the depth reaches the boundary.
      EXPECT_LT(sampled_distance(boundary, qx + c.depth * c.nx, qy + c.depth * c.ny), tol);
    } else {
      ++n_out;
      EXPECT_NEAR(std::hypot(qx - c.cx, qy - c.cy), ref, tol) << "distance at (" << qx << ", " << qy << ")";
      EXPECT_LT(sampled_distance(boundary, c.cx, c.cy), tol);
    }
  }
  EXPECT_GT(n_in, 30);
  EXPECT_GT(n_out, 30);
}

void add_segment(std::vector<std::pair<double, double>>& b, double x0, double y0, double x1, double y1, int n) {
  for (int k = 0; k <= n; ++k) b.push_back({x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n});
}

TEST(WallGeometry, ArcBandMatchesBruteForce) {
  // A band straddling the atan2 cut (angles around pi) to test the wrap.
  const ArcBandShape<double> s{0.005, 0.01, 0.03, 0.0015, 2.5, 3.6};
  std::vector<std::pair<double, double>> b;
  for (double rho : {s.arc_radius - s.half_thickness, s.arc_radius + s.half_thickness})
    for (int k = 0; k <= 20000; ++k) {
      const double a = s.a0 + (s.a1 - s.a0) * k / 20000;
      b.push_back({s.cx + rho * std::sin(a), s.cy + rho * std::cos(a)});
    }
  for (double a : {s.a0, s.a1})
    add_segment(b, s.cx + (s.arc_radius - s.half_thickness) * std::sin(a), s.cy + (s.arc_radius - s.half_thickness) * std::cos(a),
                s.cx + (s.arc_radius + s.half_thickness) * std::sin(a), s.cy + (s.arc_radius + s.half_thickness) * std::cos(a), 2000);
  auto inside = [&](double x, double y) {
    const double rho = std::hypot(x - s.cx, y - s.cy);
    double a = std::atan2(x - s.cx, y - s.cy);
    if (a < 0) a += 2 * M_PI;
    return rho >= s.arc_radius - s.half_thickness && rho <= s.arc_radius + s.half_thickness && a >= s.a0 && a <= s.a1;
  };
  check_shape(s, b, inside, -0.04, 0.04, 2e-6);
}

TEST(WallGeometry, RotatedRectangleMatchesBruteForce) {
  const auto s = RectangleShape<double>::make(2.0, 0.004, 0.042, 0.0015);
  std::vector<std::pair<double, double>> b;
  auto corner = [&](double u, double v) { return std::pair{u * s.ux - v * s.uy, u * s.uy + v * s.ux}; };
  const std::pair<double, double> c[4] = {corner(s.u0, -s.half_thickness), corner(s.u1, -s.half_thickness), corner(s.u1, s.half_thickness),
                                          corner(s.u0, s.half_thickness)};
  for (int k = 0; k < 4; ++k) add_segment(b, c[k].first, c[k].second, c[(k + 1) % 4].first, c[(k + 1) % 4].second, 20000);
  auto inside = [&](double x, double y) {
    const double u = x * s.ux + y * s.uy, v = -x * s.uy + y * s.ux;
    return u >= s.u0 && u <= s.u1 && std::abs(v) <= s.half_thickness;
  };
  check_shape(s, b, inside, -0.045, 0.045, 3e-6);
}

TEST(WallGeometry, PrismTopFaceEdgeAndInside) {
  const auto p = DiscPrism<double>::make(DiscShape<double>{0, 0, 0.007}, 0.0005, 0.0165);
  Vec3<double> n;
  double ov;
  // Above the top face, within reach.
  ASSERT_TRUE(p.contact({0.003, 0, 0.0175}, 0.0015, n, ov));
  EXPECT_NEAR(ov, 0.0005, 1e-15);
  EXPECT_EQ(n, (Vec3<double>{0, 0, 1}));
  // Beside the curved face.
  ASSERT_TRUE(p.contact({0.008, 0, 0.01}, 0.0015, n, ov));
  EXPECT_NEAR(ov, 0.0005, 1e-15);
  EXPECT_NEAR(n.x, 1, 1e-15);
  // Off the top rim: distance to the edge circle.
  ASSERT_TRUE(p.contact({0.0078, 0, 0.0173}, 0.0015, n, ov));
  EXPECT_NEAR(ov, 0.0015 - std::hypot(0.0008, 0.0008), 1e-12);
  EXPECT_NEAR(n.x, std::sqrt(0.5), 1e-12);
  // Centre inside the solid, nearest face the curved one.
  ASSERT_TRUE(p.contact({0.0065, 0, 0.008}, 0.0015, n, ov));
  EXPECT_NEAR(ov, 0.002, 1e-15);
  EXPECT_NEAR(n.x, 1, 1e-15);
  EXPECT_FALSE(p.contact({0.0, 0.0086, 0.01}, 0.0015, n, ov));
  EXPECT_FALSE(p.contact({0.0, 0.0, 0.0185}, 0.0015, n, ov));
}

TEST(WallGeometry, VesselAndBase) {
  const CylinderInsideWall<double> c{0.047};
  Vec3<double> n;
  double ov;
  ASSERT_TRUE(c.contact({0, 0.046, 0.01}, 0.0015, n, ov));
  EXPECT_NEAR(ov, 0.0005, 1e-15);
  EXPECT_NEAR(n.y, -1, 1e-15);
  EXPECT_FALSE(c.contact({0.03, 0.03, 0.01}, 0.0015, n, ov));
  const PlaneWall<double> base{{0, 0, 0}, {0, 0, 1}};
  ASSERT_TRUE(base.contact({0.01, 0, 0.001}, 0.0015, n, ov));
  EXPECT_NEAR(ov, 0.0005, 1e-15);
}

TEST(WallGeometry, RetreatCurveBladeFollowsTheSpec) {
  const double rh = 0.007, rt = 0.042, psi = 30 * M_PI / 180;
  const RetreatArc arc = RetreatArc::make(rh, rt, psi);
  const double rho = arc.arc_radius_m;
  // Tip on the tip radius.
  const double tx = rh + rho * std::sin(arc.a_tip), ty = rho * std::cos(arc.a_tip) - rho;
  EXPECT_NEAR(std::hypot(tx, ty), rt, 1e-12);
  // Angle between the centre line's tangent and the radius at the tip is psi;
  // the tip trails (negative polar angle, clockwise for anticlockwise rotation).
  const double tanx = std::cos(arc.a_tip), tany = -std::sin(arc.a_tip);
  EXPECT_NEAR(std::acos((tanx * tx + tany * ty) / rt), psi, 1e-12);
  EXPECT_LT(arc.tip_polar_angle, 0);
  // In the assembled impeller, blade 1's tip lies on the +x axis: the
  // centre-line point at radius rt has polar angle 0 and is inside the blade.
  Simulation<double, SpringDashpot> s(2);
  s.set_domain({-0.05, -0.05, -0.01}, {0.05, 0.05, 0.2});
  add_mixer(s, MixerGeometry::reference(), 0, 1);
  const auto& blade1 = std::get<ArcBandPrism<double>>(s.walls()[4].geometry);
  EXPECT_EQ(s.walls()[4].name, "blade 1");
  EXPECT_TRUE(blade1.shape.closest(rt - 1e-5, 0).inside);
  EXPECT_FALSE(blade1.shape.closest(rt + 1e-5, 0).inside);
  // The root is inside the hub (no crevice) and the blade leaves it radially.
  EXPECT_TRUE(blade1.shape.closest(0.0065 * std::cos(-arc.tip_polar_angle), 0.0065 * std::sin(-arc.tip_polar_angle)).inside);
}

}  // namespace
}  // namespace mixstress

namespace mixstress {
namespace {

// The spec's retreat-curve blade, thickened normal to its arc, reaches past
// the tip radius: for psi = 30 deg and 3 mm thickness by about 0.75 mm, which
// narrows the 5 mm tip gap to 4.25 mm, inside [r_min, d_max] of the 4 mm bed
// (d_max 4.84 mm) but not of the 3 mm bed (d_max 3.63 mm).
TEST(WallGeometry, RetreatBladeReachAndTipClearance) {
  const MixerGeometry g = MixerGeometry::reference();
  const double reach = blade_reach_m(g);
  EXPECT_NEAR(reach, 0.042 + 0.0015 * std::sin(30 * M_PI / 180), 2e-5);
  Simulation<double, SpringDashpot> s(2);
  s.set_domain({-0.05, -0.05, -0.01}, {0.05, 0.05, 0.2});
  add_mixer(s, g, 0, 1);
  const auto& blade1 = std::get<ArcBandPrism<double>>(s.walls()[4].geometry);
  // The extreme point found by brute force over the shape.
  double brute = 0;
  for (int iy = -400; iy <= 400; ++iy)
    for (int ix = 0; ix <= 800; ++ix) {
      const double x = 0.0375 + ix * 0.0075 / 800, y = iy * 0.005 / 400;
      if (blade1.shape.closest(x, y).inside) brute = std::max(brute, std::hypot(x, y));
    }
  EXPECT_NEAR(brute, reach, 3e-5);
  SizeDistribution four;
  four.median_diameter_m = 0.004;
  EXPECT_EQ(clearance_warnings(g, 0.5 * four.d_min(), four.d_max()).size(), 1u);
  SizeDistribution three;
  EXPECT_TRUE(clearance_warnings(g, 0.5 * three.d_min(), three.d_max()).empty());
}

}  // namespace
}  // namespace mixstress
