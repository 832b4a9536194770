#pragma once
// A capsule (axis c + s e, s in [-a, a], radius r) against the wall pieces of
// wall_geometry.hpp, in the piece's frame. Up to two points per pair; slot 0
// is on the -e side, slot 1 on the +e side. For a = 0 the one point is the
// sphere kernel's, to the bit.
//
// Where the minimum lies, by piece (f(s) = signed distance from the axis
// point c + s e to the piece):
//  * plane: f is linear, its extremes are the ends: both end spheres.
//  * inside of the vessel cylinder: the distance from the z axis is convex
//    along a line, so the penetration is largest at an end: both end
//    spheres (a rod lying across the vessel touches at both).
//  * disc and rectangle prisms (convex solids): f is convex along the
//    segment; golden-section search finds its minimum. "Exact": the search
//    keeps a minimiser in its bracket (convexity; with a wrong comparison of
//    values within rounding, the discarded part is within 1.62 rounding
//    units of the kept minimum), shrinks it 0.618x per step to below 1e-17
//    of 2a after kGoldenSteps, and the ends are candidates too: the overlap
//    is the minimum's to a few rounding units of f. A search that can no
//    longer find a touching point gives up (golden_minimum, miss_level):
//    the same contacts, to the bit, at a fifth of the steps for a miss.
//    Two points, like the plane's: the piece lies behind its supporting
//    plane at the deepest point, h(s) = f0 + (s - s0) e.n0, so g = f - h is
//    convex, >= 0 and 0 at s0; the points are the ends of {g <= eps}, the
//    part of the axis over the face (or along the edge) that holds the
//    deepest point, found by bisection. A rod lying on the hub top or a
//    blade face gets its two ends (or an end and the face edge), tilted or
//    not, and does not rock; across an edge or a curved face the interval
//    is a sliver, and one point.
//  * arc band prism: NOT convex (the inner face is concave: a rod lying
//    against it like a chord touches at both ends, as in the vessel). f is
//    sampled at kArcSamples + 1 points; the deepest sample and the deepest
//    other local minimum separated from it by a higher sample are each
//    refined by golden section within their neighbouring samples. Exact when
//    every local minimum of f has its own sample bracket (basins wider than
//    2a / kArcSamples, the spacing); the test compares it with a dense
//    sampling. Two local minima: a point at each, in order of s. One: the
//    support interval as for the convex pieces where the plane at it does
//    support the band (normals with no inward radial part: not on the inner
//    face or its edges); its annular faces are not convex, so there the
//    interval is one of the pieces of the axis over the face.
// Weights: line_contact_weight(s_1 - s_0, 2r) for two points of one support
// interval (plane and vessel: 2a), 1 for a single point and for the arc
// band's separate minima. Tangential springs per slot as for the capsule
// pair: carry_slot_history when the set of slots changes; a slot that stops
// touching drops its spring (the plane's and the vessel's two slots are
// always present, so each end keeps its own).
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "capsule_geometry.hpp"
#include "wall_geometry.hpp"

namespace mixstress {

template <class T>
struct CapsuleWallContacts {
  int count;          // present points, 0 to 2
  bool present[2];    // slot k holds a point
  Vec3<T> normal[2];  // unit, from the wall towards the axis point
  T overlap[2];       // m, r - signed distance of the axis point
  Vec3<T> point[2];   // m, the middle of the overlap
  T s[2];             // m, axial coordinate of the axis point
  T weight[2];        // share of one point's stiffness (head of the file)
};

inline constexpr int kGoldenSteps = 80;
inline constexpr int kArcSamples = 16;
inline constexpr int kBisectSteps = 64;

template <class T>
MIXSTRESS_INLINE void wall_slot(CapsuleWallContacts<T>& c, int k, Vec3<T> p, T s, T r, Vec3<T> n, T overlap) {
  c.present[k] = true;
  c.normal[k] = n;
  c.overlap[k] = overlap;
  c.point[k] = p - (r - T(0.5) * overlap) * n;
  c.s[k] = s;
}

// Plane and the vessel cylinder: the end spheres (one for a = 0). The wall
// kernel sets n and overlap whether or not it touches (branch-free), so
// both slots are present; overlap <= 0 does not touch.
template <class T, class Wall>
MIXSTRESS_INLINE void end_sphere(CapsuleWallContacts<T>& out, int k, const Wall& wall, Vec3<T> c, Vec3<T> e, T s, T r) {
  const Vec3<T> p = c + s * e;
  Vec3<T> n;
  T overlap;
  wall.contact(p, r, n, overlap);
  wall_slot(out, k, p, s, r, n, overlap);
}
template <class T, class Wall>
MIXSTRESS_INLINE CapsuleWallContacts<T> capsule_wall(const Wall& wall, Vec3<T> c, Vec3<T> e, T a, T r) {
  static_assert(std::is_same_v<Wall, PlaneWall<T>> || std::is_same_v<Wall, CylinderInsideWall<T>>, "end spheres: plane, vessel");
  CapsuleWallContacts<T> out{};
  out.count = a > T(0) ? 2 : 1;
  end_sphere(out, 0, wall, c, e, -a, r);
  out.weight[0] = T(1);
  if (out.count == 2) {
    end_sphere(out, 1, wall, c, e, a, r);
    out.weight[0] = out.weight[1] = line_contact_weight(T(2) * a, T(2) * r);
  }
  return out;
}

// Golden-section minimum of f over [lo, hi], the ends included as
// candidates; returns the minimiser in s_best and the value. With
// give_up_above: returns +inf (s_best unset) as soon as the minimum is
// known to lie above it. f is 1-Lipschitz (a distance along a unit axis),
// so no point of the bracket is below f(x1) - (hi - lo); the rest of the
// search would only have placed a point that does not touch, so giving up
// changes no result (a rod near a blade that misses it: most of them).
template <class T, class F>
MIXSTRESS_INLINE T golden_minimum(const F& f, T lo, T hi, T& s_best, T give_up_above = std::numeric_limits<T>::infinity()) {
  const T g = T(0.6180339887498949);
  T best = f(lo);
  s_best = lo;
  const T f_hi = f(hi);
  if (f_hi < best) {
    best = f_hi;
    s_best = hi;
  }
  T x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  T f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < kGoldenSteps; ++it) {
    if (std::min(f1, f2) - (hi - lo) > give_up_above) return std::numeric_limits<T>::infinity();
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  if (f1 < best) {
    best = f1;
    s_best = x1;
  }
  if (f2 < best) {
    best = f2;
    s_best = x2;
  }
  return best;
}

// The point at s with the piece's normal there. With the bound checks of
// Prism::contact left out, overlap = r - f is its r - dist or r + depth.
template <class T, class Shape>
MIXSTRESS_INLINE void prism_slot(CapsuleWallContacts<T>& out, int k, const Prism<T, Shape>& w, Vec3<T> c, Vec3<T> e, T s, T r,
                                 T weight = T(1)) {
  const Vec3<T> p = c + s * e;
  Vec3<T> n;
  const T f = w.signed_distance(p, n);
  wall_slot(out, k, p, s, r, n, r - f);
  out.weight[k] = weight;
}

// The end of {g <= eps} from s0 (g(s0) = 0) towards `end`, g = f - h
// nondecreasing that way (convex, minimal at s0); an end within `snap` of
// s0 is s0 (support_slots). The bisection keeps g(in) <= eps < g(out) with
// in between s0 and out, so once |out - s0| <= snap the end it would find
// is within snap too (rounding of a difference is monotone): s0, found
// after ~15 steps instead of ~55 for the one point on an edge or a curved
// face.
template <class T, class F>
MIXSTRESS_INLINE T support_end(const F& f, T s0, T f0, T slope, T end, T eps, T snap) {
  const auto g = [&](T s) { return f(s) - (f0 + (s - s0) * slope); };
  const auto snapped = [&](T s) { return std::abs(s - s0) <= snap ? s0 : s; };
  if (g(end) <= eps) return snapped(end);
  T in = s0, out = end;
  for (int it = 0; it < kBisectSteps; ++it) {
    if (std::abs(out - s0) <= snap) return s0;
    const T mid = T(0.5) * (in + out);
    if (mid == in || mid == out) break;  // adjacent numbers: every further step would repeat this one
    if (g(mid) <= eps) in = mid;
    else out = mid;
  }
  return snapped(in);
}

// Whether the plane at the nearest point q with outward normal n has the
// whole piece behind it: always for a convex shape; for the arc band not on
// its concave inner face or the edges of it (an inward radial part).
template <class T>
MIXSTRESS_INLINE bool supporting_plane(const DiscShape<T>&, Vec3<T>, Vec3<T>) {
  return true;
}
template <class T>
MIXSTRESS_INLINE bool supporting_plane(const RectangleShape<T>&, Vec3<T>, Vec3<T>) {
  return true;
}
template <class T>
MIXSTRESS_INLINE bool supporting_plane(const ArcBandShape<T>& s, Vec3<T> q, Vec3<T> n) {
  const T rx = q.x - s.cx, ry = q.y - s.cy;
  return n.x * rx + n.y * ry >= -T(1e-9) * std::sqrt(rx * rx + ry * ry);
}

// One point at the deepest s0, or two at the ends of its support interval
// (head of the file). eps: 64 rounding units of the coordinates, above the
// noise of g and far below any overlap.
template <class T, class Shape, class F>
MIXSTRESS_INLINE void support_slots(CapsuleWallContacts<T>& out, const Prism<T, Shape>& w, const F& f, Vec3<T> c, Vec3<T> e, T a, T r,
                                    T s0) {
  Vec3<T> n0;
  const T f0 = w.signed_distance(c + s0 * e, n0);
  const Vec3<T> q0 = c + s0 * e - f0 * n0;
  if (a > T(0) && f0 < r && supporting_plane(w.shape, q0, n0)) {
    const T size = std::max(std::max(std::abs(c.x), std::abs(c.y)), std::abs(c.z)) + a + r;
    const T eps = T(64) * std::numeric_limits<T>::epsilon() * size;
    const T slope = dot(e, n0);
    // An end within 8 sqrt(eps size) (~1e-6 size) of s0 is s0: across an
    // edge or a curved face of radius R < size, {g <= eps} is a sliver
    // around s0 (half width <= sqrt(2 R eps)) whose ends are up to eps
    // shallower; the one point at s0 keeps the exact minimum's overlap.
    const T snap = T(8) * std::sqrt(eps * size);
    const T s_lo = support_end(f, s0, f0, slope, -a, eps, snap), s_hi = support_end(f, s0, f0, slope, a, eps, snap);
    if (s_lo < s_hi) {
      const T weight = line_contact_weight(s_hi - s_lo, T(2) * r);
      out.count = 2;
      prism_slot(out, 0, w, c, e, s_lo, r, weight);
      prism_slot(out, 1, w, c, e, s_hi, r, weight);
      return;
    }
  }
  out.count = 1;
  prism_slot(out, s0 > T(0) ? 1 : 0, w, c, e, s0, r);
}

// No point (count 0) when the capsule's bounding sphere misses the piece's
// z range or bounding cylinder (the bound checks of Prism::contact), so that
// far pairs skip the search.
template <class T, class Shape>
MIXSTRESS_INLINE bool capsule_misses(const Prism<T, Shape>& w, Vec3<T> c, T a, T r) {
  const T reach = a + r;
  const T radial = w.bound_radius + reach;
  return c.z - reach >= w.z1 || c.z + reach <= w.z0 || c.x * c.x + c.y * c.y >= radial * radial;
}

// A distance along the axis above which the capsule certainly does not
// touch: r with a margin of 1024 rounding units of the coordinates, far
// above the rounding of f (and below any overlap that matters), so that a
// search given up there (golden_minimum) would have found no touching point.
template <class T>
MIXSTRESS_INLINE T miss_level(Vec3<T> c, T a, T r) {
  const T size = std::max(std::max(std::abs(c.x), std::abs(c.y)), std::abs(c.z)) + a + r;
  return r + T(1024) * std::numeric_limits<T>::epsilon() * size;
}

// Convex prisms (hub and shaft disc, flat blade rectangle): the minimum of
// the convex f and its support interval.
template <class T, class Shape>
MIXSTRESS_INLINE CapsuleWallContacts<T> capsule_wall(const Prism<T, Shape>& w, Vec3<T> c, Vec3<T> e, T a, T r) {
  CapsuleWallContacts<T> out{};
  if (capsule_misses(w, c, a, r)) return out;
  const auto f = [&](T s) {
    Vec3<T> n;
    return w.signed_distance(c + s * e, n);
  };
  T s = T(0);
  if (a > T(0)) {
    // f is convex, and outside the piece its slope along e is e.n (n the
    // unit normal from the nearest point): f(s) >= f(0) - a |e.n| over the
    // axis, so a rod that cannot reach the piece skips the search (most of
    // those marked near a blade; they would give no touching point).
    Vec3<T> n0;
    const T f0 = w.signed_distance(c, n0);
    if (f0 > T(0) && f0 - a * std::abs(dot(e, n0)) >= r * (T(1) + T(64) * std::numeric_limits<T>::epsilon())) return out;
    if (golden_minimum(f, -a, a, s, miss_level(c, a, r)) == std::numeric_limits<T>::infinity()) return out;
  }
  support_slots(out, w, f, c, e, a, r, s);
  return out;
}

// Arc band prism (retreat-curve blade), see the head of the file.
template <class T>
MIXSTRESS_INLINE CapsuleWallContacts<T> capsule_wall(const ArcBandPrism<T>& w, Vec3<T> c, Vec3<T> e, T a, T r) {
  const auto f = [&](T s) {
    Vec3<T> n;
    return w.signed_distance(c + s * e, n);
  };
  CapsuleWallContacts<T> out{};
  if (capsule_misses(w, c, a, r)) return out;
  if (!(a > T(0))) {
    out.count = 1;
    prism_slot(out, 0, w, c, e, T(0), r);
    return out;
  }
  constexpr int N = kArcSamples;
  const T h = T(2) * a / T(N);
  T fs[N + 1];
  int k0 = 0;
  for (int k = 0; k <= N; ++k) {
    fs[k] = f(-a + h * T(k));
    if (fs[k] < fs[k0]) k0 = k;
  }
  // Every point of the axis is within h/2 of a sample (f 1-Lipschitz):
  // none can touch, and the refinements would place no touching point.
  if (fs[k0] - T(0.5) * h > miss_level(c, a, r)) return out;
  // Deepest other local minimum with a higher sample between it and k0.
  int k1 = -1;
  for (int k = 0; k <= N; ++k) {
    const bool local = (k == 0 || fs[k] <= fs[k - 1]) && (k == N || fs[k] <= fs[k + 1]);
    if (!local || k == k0 || (k1 >= 0 && fs[k] >= fs[k1])) continue;
    T ridge = fs[k];
    for (int j = std::min(k, k0); j <= std::max(k, k0); ++j) ridge = std::max(ridge, fs[j]);
    if (ridge > fs[k]) k1 = k;
  }
  T s[2];
  const int ks[2] = {k0, k1};
  for (int m = 0; m < 2; ++m) {
    if (ks[m] < 0) continue;
    const T lo = -a + h * T(std::max(ks[m] - 1, 0)), hi = -a + h * T(std::min(ks[m] + 1, N));
    golden_minimum(f, lo, hi, s[m]);
  }
  if (k1 < 0) {
    support_slots(out, w, f, c, e, a, r, s[0]);
    return out;
  }
  out.count = 2;
  const bool swap = s[1] < s[0];
  prism_slot(out, 0, w, c, e, swap ? s[1] : s[0], r);
  prism_slot(out, 1, w, c, e, swap ? s[0] : s[1], r);
  return out;
}

}  // namespace mixstress
