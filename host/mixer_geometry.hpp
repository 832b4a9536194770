#pragma once
// The agitated vessel of ../shared/spec/hare-bed.md: flat base, cylindrical
// wall, and an impeller of two blades (retreat-curve arcs or flat radial
// slabs) on a hub and shaft, all as analytic wall pieces.
#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "errors.hpp"
#include "simulation.hpp"

namespace mixstress {

enum class BladeShape { retreat_curve, flat };

struct MixerGeometry {
  double vessel_radius_m = 0.047;
  BladeShape blade = BladeShape::retreat_curve;
  int blade_count = 2;
  double hub_radius_m = 0.007;       // blade root radius; the hub is a solid cylinder (0: no hub)
  double blade_root_radius_m = 0.007;
  double tip_radius_m = 0.042;
  double blade_bottom_m = 0.0005;    // base clearance
  double blade_top_m = 0.0165;
  double blade_thickness_m = 0.003;
  double tip_angle_deg = 30;         // psi: angle of the blade to the radius at the tip
  double shaft_radius_m = 0.005;
  double shaft_bottom_m = 0.0165;    // the shaft starts on top of the hub
  double shaft_top_m = 0.25;
  double rpm = 78;                   // anticlockwise seen from +z

  static MixerGeometry reference() { return {}; }
  // The LIGGGHTS model of ../shared/anchors/liggghts: flat blades r = 4..46 mm,
  // z = 1..14 mm, 3 mm thick, shaft r = 5 mm from z = 0.9 mm, no hub.
  static MixerGeometry liggghts_anchor() {
    MixerGeometry g;
    g.blade = BladeShape::flat;
    g.hub_radius_m = 0;
    g.blade_root_radius_m = 0.004;
    g.tip_radius_m = 0.046;
    g.blade_bottom_m = 0.001;
    g.blade_top_m = 0.014;
    g.tip_angle_deg = 0;
    g.shaft_bottom_m = 0.0009;
    g.shaft_top_m = 0.1;
    return g;
  }
  double omega_rad_s() const { return rpm * 2 * M_PI / 60; }
  double inner_radius_m() const { return std::max(hub_radius_m, shaft_radius_m); }
};

// Centre line of a retreat-curve blade: a circular arc leaving (r_root, 0)
// radially and bending clockwise so that it meets the radius at the tip
// radius at angle psi. In the frame of the arc centre C = (r_root, -rho),
// points are C + rho (sin a, cos a), a from 0 (root) to a_tip.
struct RetreatArc {
  double arc_radius_m;
  double a_tip;          // rad
  double tip_polar_angle;  // rad, polar angle of the tip point (negative: it trails)

  static RetreatArc make(double r_root, double r_tip, double psi_rad) {
    RetreatArc a{};
    a.arc_radius_m = (r_tip * r_tip - r_root * r_root) / (2 * r_tip * std::sin(psi_rad));
    const double rho = a.arc_radius_m;
    auto radius_at = [&](double al) { return std::hypot(r_root + rho * std::sin(al), rho * std::cos(al) - rho); };
    double lo = 0, hi = M_PI * 0.9;
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      (radius_at(mid) < r_tip ? lo : hi) = mid;
    }
    a.a_tip = 0.5 * (lo + hi);
    a.tip_polar_angle = std::atan2(rho * std::cos(a.a_tip) - rho, r_root + rho * std::sin(a.a_tip));
    return a;
  }
};

inline void validate(const MixerGeometry& g) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError(fmt::format("{} = {} m must be positive", what, v));
  };
  positive(g.vessel_radius_m, "vessel radius");
  positive(g.tip_radius_m, "blade tip radius");
  positive(g.blade_thickness_m, "blade thickness");
  positive(g.shaft_radius_m, "shaft radius");
  if (g.blade_count < 1 || g.blade_count > 8) throw InputError(fmt::format("blade count {} out of range [1, 8]", g.blade_count));
  if (g.tip_radius_m >= g.vessel_radius_m)
    throw InputError(fmt::format("blade tip radius {} m must be below the vessel radius {} m", g.tip_radius_m, g.vessel_radius_m));
  if (g.blade_root_radius_m >= g.tip_radius_m)
    throw InputError(fmt::format("blade root radius {} m must be below the tip radius {} m", g.blade_root_radius_m, g.tip_radius_m));
  if (!(g.blade_top_m > g.blade_bottom_m) || g.blade_bottom_m < 0)
    throw InputError(fmt::format("blade spans z = {} .. {} m: need 0 <= bottom < top", g.blade_bottom_m, g.blade_top_m));
  if (g.blade == BladeShape::retreat_curve && !(g.tip_angle_deg > 0 && g.tip_angle_deg < 80))
    throw InputError(fmt::format("retreat-curve tip angle {} deg out of range (0, 80) deg (use the flat blade for 0)", g.tip_angle_deg));
}

// Farthest point of a blade from the axis. For the retreat curve this is the
// outer corner of the tip's end face (the blade is thickened normal to the
// arc, so that corner stands about (t/2) sin(psi) beyond the tip radius).
inline double blade_reach_m(const MixerGeometry& g) {
  const double h = 0.5 * g.blade_thickness_m;
  if (g.blade == BladeShape::flat) return std::hypot(g.tip_radius_m, h);
  const RetreatArc arc = RetreatArc::make(g.blade_root_radius_m, g.tip_radius_m, g.tip_angle_deg * M_PI / 180);
  double reach = 0;
  for (int k = 0; k <= 2000; ++k) {  // the outer arc and the tip's end face
    const double a = arc.a_tip * k / 2000;
    const double rho_out = arc.arc_radius_m + h;
    reach = std::max(reach, std::hypot(g.blade_root_radius_m + rho_out * std::sin(a), rho_out * std::cos(a) - arc.arc_radius_m));
    const double rho = arc.arc_radius_m - h + 2 * h * k / 2000;
    reach = std::max(reach, std::hypot(g.blade_root_radius_m + rho * std::sin(arc.a_tip), rho * std::cos(arc.a_tip) - arc.arc_radius_m));
  }
  return reach;
}

// Gaps between a moving blade and a wall that lie in [r_min, d_max] trap
// particles and give huge false forces (spec, section 1).
inline std::vector<std::string> clearance_warnings(const MixerGeometry& g, double r_min, double d_max) {
  std::vector<std::string> w;
  auto check = [&](double gap, const char* what) {
    if (gap >= r_min && gap <= d_max)
      w.push_back(fmt::format("{} clearance {:.3g} mm lies in [r_min, d_max] = [{:.3g}, {:.3g}] mm: particles can be pinched",
                              what, gap * 1e3, r_min * 1e3, d_max * 1e3));
  };
  check(g.blade_bottom_m, "blade-base");
  const double tip_gap = g.vessel_radius_m - blade_reach_m(g);
  check(tip_gap, "blade tip-vessel wall");
  // A flat blade's face meets the wall head-on: two particles side by side
  // wedge between its tip and the wall when the gap lies between two of the
  // smallest and two of the largest diameters (a retreat blade's swept-back
  // tip lets them slide past).
  if (g.blade == BladeShape::flat && tip_gap >= 4 * r_min && tip_gap <= 2 * d_max)
    w.push_back(fmt::format("flat-blade tip-vessel wall clearance {:.3g} mm lies in [2 d_min, 2 d_max] = [{:.3g}, {:.3g}] mm: two "
                            "particles side by side can wedge between the blade tip and the wall",
                            tip_gap * 1e3, 4 * r_min * 1e3, 2 * d_max * 1e3));
  if (g.hub_radius_m > 0) check(g.blade_bottom_m, "hub-base");
  if (g.shaft_bottom_m < g.blade_top_m) check(g.shaft_bottom_m, "shaft-base");
  return w;
}

// Adds the vessel (base, wall) and the impeller (one rotating body) to the
// simulation. Returns the impeller's body index. Materials: `vessel_material`
// for base and wall, `impeller_material` for hub, shaft and blades.
template <class T, class Model>
int add_mixer(Simulation<T, Model>& sim, const MixerGeometry& g, int vessel_material, int impeller_material) {
  validate(g);
  sim.add_wall("base", PlaneWall<T>{{0, 0, 0}, {0, 0, 1}}, vessel_material);
  sim.add_wall("vessel wall", CylinderInsideWall<T>{T(g.vessel_radius_m)}, vessel_material);
  const int body = sim.add_body("impeller", g.omega_rad_s());
  const T z0 = T(g.blade_bottom_m), z1 = T(g.blade_top_m), h = T(0.5 * g.blade_thickness_m);
  if (g.hub_radius_m > 0)
    sim.add_wall("hub", DiscPrism<T>::make(DiscShape<T>{0, 0, T(g.hub_radius_m)}, z0, z1), impeller_material, body);
  sim.add_wall("shaft", DiscPrism<T>::make(DiscShape<T>{0, 0, T(g.shaft_radius_m)}, T(g.shaft_bottom_m), T(g.shaft_top_m)),
               impeller_material, body);
  // Blade 1 has its tip on the +x axis of the impeller frame.
  for (int b = 0; b < g.blade_count; ++b) {
    const double turn = 2 * M_PI * b / g.blade_count;
    const std::string name = fmt::format("blade {}", b + 1);
    if (g.blade == BladeShape::flat) {
      // The slab starts 2 mm inside the root so no crevice opens at the hub.
      const double u0 = g.hub_radius_m > 0 ? g.blade_root_radius_m - 0.002 : g.blade_root_radius_m;
      sim.add_wall(name, RectanglePrism<T>::make(RectangleShape<T>::make(T(turn), T(u0), T(g.tip_radius_m), h), z0, z1),
                   impeller_material, body);
    } else {
      const RetreatArc arc = RetreatArc::make(g.blade_root_radius_m, g.tip_radius_m, g.tip_angle_deg * M_PI / 180);
      const double rot = turn - arc.tip_polar_angle;  // puts the tip at polar angle `turn`
      const double cx = g.blade_root_radius_m * std::cos(rot) + arc.arc_radius_m * std::sin(rot);
      const double cy = g.blade_root_radius_m * std::sin(rot) - arc.arc_radius_m * std::cos(rot);
      // Start the arc 2 mm inside the hub (no crevice at the root).
      const double a_start = (g.hub_radius_m > 0 ? -0.002 / arc.arc_radius_m : 0) - rot;
      ArcBandShape<T> s{T(cx), T(cy), T(arc.arc_radius_m), h, T(a_start), T(arc.a_tip - rot)};
      sim.add_wall(name, ArcBandPrism<T>::make(s, z0, z1), impeller_material, body);
    }
  }
  return body;
}

}  // namespace mixstress
