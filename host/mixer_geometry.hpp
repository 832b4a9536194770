#pragma once
// The agitated vessel of ../shared/spec/hare-bed.md: flat base, cylindrical
// wall, and an impeller of two blades (retreat-curve arcs or flat radial
// slabs) on a hub and shaft: the numbers only, with no engine code (the
// wall pieces are built from them in mixer_scene.hpp, the pictures draw them).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "errors.hpp"

namespace mixstress {

enum class BladeShape { retreat_curve, flat };

struct MixerGeometry {
  double vessel_radius_m = 0.047;
  BladeShape blade = BladeShape::retreat_curve;
  int blade_count = 2;
  double hub_radius_m = 0.007;  // blade root radius; the hub is a solid cylinder (0: no hub)
  double blade_root_radius_m = 0.007;
  double tip_radius_m = 0.042;
  double blade_bottom_m = 0.0005;  // base clearance
  double blade_top_m = 0.0165;
  double blade_thickness_m = 0.003;
  double tip_angle_deg = 30;  // psi: angle of the blade to the radius at the tip
  double shaft_radius_m = 0.005;
  double shaft_bottom_m = 0.0165;  // the shaft starts on top of the hub
  double shaft_top_m = 0.25;
  double rpm = 78;  // anticlockwise seen from +z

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
  double a_tip;            // rad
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
      w.push_back(fmt::format("{} clearance {:.3g} mm lies in [r_min, d_max] = [{:.3g}, {:.3g}] mm: particles can be pinched", what,
                              gap * 1e3, r_min * 1e3, d_max * 1e3));
  };
  check(g.blade_bottom_m, "blade-base");
  const double tip_gap = g.vessel_radius_m - blade_reach_m(g);
  check(tip_gap, "blade tip-vessel wall");
  // A flat blade's face meets the wall head-on: two particles side by side
  // wedge between its tip and the wall when the gap lies between two of the
  // smallest and two of the largest diameters (a retreat blade's swept-back
  // tip lets them slide past).
  if (g.blade == BladeShape::flat && tip_gap >= 4 * r_min && tip_gap <= 2 * d_max)
    w.push_back(
        fmt::format("flat-blade tip-vessel wall clearance {:.3g} mm lies in [2 d_min, 2 d_max] = [{:.3g}, {:.3g}] mm: two "
                    "particles side by side can wedge between the blade tip and the wall",
                    tip_gap * 1e3, 4 * r_min * 1e3, 2 * d_max * 1e3));
  if (g.hub_radius_m > 0) check(g.blade_bottom_m, "hub-base");
  if (g.shaft_bottom_m < g.blade_top_m) check(g.shaft_bottom_m, "shaft-base");
  return w;
}

// Blade b (0-based) in the impeller frame, blade 1's tip on the +x axis:
// the one construction that add_mixer builds its wall piece from and the
// pictures draw. A flat blade is a slab of half thickness h along the polar
// angle turn_rad, from u_start_m to u_end_m; a retreat-curve blade is a band
// of half thickness h around the arc of centre (centre_x_m, centre_y_m) and
// radius arc_radius_m, points C + rho (sin a, cos a) for a in
// [a_start_rad, a_end_rad]. Both start 2 mm inside the hub, so no crevice
// opens at the root.
struct BladeLayout {
  BladeShape shape = BladeShape::flat;
  double half_thickness_m = 0;
  double turn_rad = 0;  // polar angle of the tip
  double u_start_m = 0, u_end_m = 0;
  double centre_x_m = 0, centre_y_m = 0, arc_radius_m = 0, a_start_rad = 0, a_end_rad = 0;
};

inline BladeLayout blade_layout(const MixerGeometry& g, int b) {
  BladeLayout l;
  l.shape = g.blade;
  l.half_thickness_m = 0.5 * g.blade_thickness_m;
  l.turn_rad = 2 * M_PI * b / g.blade_count;
  if (g.blade == BladeShape::flat) {
    l.u_start_m = g.hub_radius_m > 0 ? g.blade_root_radius_m - 0.002 : g.blade_root_radius_m;
    l.u_end_m = g.tip_radius_m;
    return l;
  }
  const RetreatArc arc = RetreatArc::make(g.blade_root_radius_m, g.tip_radius_m, g.tip_angle_deg * M_PI / 180);
  const double rot = l.turn_rad - arc.tip_polar_angle;  // puts the tip at polar angle `turn`
  l.arc_radius_m = arc.arc_radius_m;
  l.centre_x_m = g.blade_root_radius_m * std::cos(rot) + arc.arc_radius_m * std::sin(rot);
  l.centre_y_m = g.blade_root_radius_m * std::sin(rot) - arc.arc_radius_m * std::cos(rot);
  l.a_start_rad = (g.hub_radius_m > 0 ? -0.002 / arc.arc_radius_m : 0) - rot;
  l.a_end_rad = arc.a_tip - rot;
  return l;
}

}  // namespace mixstress
