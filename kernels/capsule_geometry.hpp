#pragma once
// Contact geometry of sphero-cylinders (capsules, the rod particles): the
// axis segment c + s e, s in [-a, a] (e unit, a = L_c / 2), swept by a
// sphere of radius r. a = 0 is a sphere and gives the sphere formulas.
// Pure functions of plain values: no allocation, no virtual calls.
#include <algorithm>
#include <cmath>
#include <limits>

#include "contact_types.hpp"
#include "vec3.hpp"

namespace mixstress {

// Up to two contact points of a capsule pair (i the owner, j the other).
// Slot identity (the index k of a point):
//  * parallel regime, projections overlapping over an interval [lo, hi] of
//    the owner's axis: slot 0 at lo (the end nearer the owner's -e end),
//    slot 1 at hi. lo < hi always, so an end keeps its slot from step to
//    step however the rods slide.
//  * one point: the slot of the interval end it is nearer to (|s - lo| vs
//    |s - hi|; a gap or an end-to-end touch puts it at the owner's end it
//    touches: 0 at -a, 1 at +a; a tie, as for a one-point interval, by the
//    owner's half, s > 0: 1). So an interval that shrinks to a point hands
//    it to the slot of the end it came from.
// A slot that holds no point has present[k] = false. A present slot may not
// touch (overlap <= 0): like PlaneWall, every value is set either way.
template <class T>
struct CapsuleContacts {
  int count;            // present points, 1 or 2
  bool present[2];      // slot k holds a point
  Vec3<T> normal[2];    // unit, from j towards i
  T overlap[2];         // m, r_i + r_j - distance
  Vec3<T> point[2];     // m, the middle of the overlap
  T s_i[2], s_j[2];     // m, axial coordinates of the closest points
  T weight[2];          // share of the pair's stiffness (see below)
  bool two_point_mode;  // in the parallel regime: pass back next step
};

// Parallel test on the unit axes, scale-free: 1 - (e_i.e_j)^2 = |e_i x e_j|^2
// (the cross product keeps its relative accuracy near parallel, where
// 1 - b^2 cancels) against `enter`, or `leave` (> enter) if the pair was in
// the regime last step, so that it does not flicker at the threshold.
template <class T>
struct ParallelTolerance {
  T enter, leave;
};

// The regime puts the points at the interval ends, not at the closest
// approach: skew axes at angle theta misplace them across by up to
// theta * interval / 2. A tolerance where that stays below a fraction f of
// the typical overlap (m) for rods of length L_c (m):
template <class T>
inline ParallelTolerance<T> parallel_tolerance_for(T overlap_m, T cylinder_length_m, T fraction = T(0.1)) {
  const T theta = fraction * overlap_m / cylinder_length_m;
  return {theta * theta, T(4) * theta * theta};
}

// Weights (a choice for the force model, which may ignore them): two points
// of a line contact share the stiffness of one point when they coincide and
// carry one each once the interval is longer than r_i + r_j:
//   w = 1/2 + 1/2 min(1, (hi - lo) / (r_i + r_j)),
// so the total normal stiffness is continuous when an interval shrinks to an
// end-to-end touch (2 x 1/2 -> 1), and a tilted pair whose far end has lifted
// (its overlap < 0) carries the one touching point at weight 1, as the
// single-point regime does after it leaves (for intervals longer than
// r_i + r_j; shorter ones jump by up to 1/2 there). The wall kernels use the
// same rule with 2r.
template <class T>
MIXSTRESS_INLINE T line_contact_weight(T interval_m, T radius_sum_m) {
  return T(0.5) + T(0.5) * std::min(T(1), interval_m / radius_sum_m);
}
//
// Tangential history: the caller keeps one spring xi_k per slot; the force
// of slot k is w_k k_t xi_k. While the set of present slots is unchanged
// each spring stays with its slot (the same physical point, by the rule
// above). When the set changes (one <-> two points, or a single point that
// changes slot) carry_slot_history gives every present slot the old total
// sum_k w_k xi_k divided by the new sum of weights, so the total spring
// force is neither lost nor doubled. A present slot that stops touching
// drops its spring (that contact has ended, as for spheres).
template <class T>
MIXSTRESS_INLINE void carry_slot_history(const T w_old[2], const T w_new[2], Vec3<T> xi[2]) {
  const bool same = (w_old[0] > T(0)) == (w_new[0] > T(0)) && (w_old[1] > T(0)) == (w_new[1] > T(0));
  if (same) return;
  const Vec3<T> total = w_old[0] * xi[0] + w_old[1] * xi[1];
  const T inv = T(1) / (w_new[0] + w_new[1]);
  for (int k = 0; k < 2; ++k) xi[k] = w_new[k] > T(0) ? inv * total : Vec3<T>{0, 0, 0};
}

// A unit normal where the axes meet (distance 0): along e_i x e_j (a fixed
// sign: the order i, j); for parallel coincident axes, a fixed perpendicular
// to e_i (from the coordinate axis least aligned with it: some component of
// a unit vector is below 0.58 in magnitude). Without branches, like the
// rest of the pair geometry below: the rods' pair lanes
// (kernels/rod_lanes.hpp) run it across many pairs at once.
template <class T>
MIXSTRESS_INLINE Vec3<T> capsule_crossing_normal(Vec3<T> ei, Vec3<T> ej) {
  const Vec3<T> c = cross(ei, ej);
  const bool x = std::abs(ei.x) < T(0.58), y = std::abs(ei.y) < T(0.58);
  const Vec3<T> h{x ? T(1) : T(0), !x && y ? T(1) : T(0), !x && !y ? T(1) : T(0)};
  const Vec3<T> alt = cross(ei, h);
  const bool use_alt = !(norm2(c) > std::numeric_limits<T>::min());
  const Vec3<T> n{use_alt ? alt.x : c.x, use_alt ? alt.y : c.y, use_alt ? alt.z : c.z};
  return (T(1) / std::sqrt(norm2(n))) * n;
}

// The contact of slot k from the closest points s on i and t on j: the
// sphere pair at those points, the offset w0 + (s e_i - t e_j) (w0 = c_i -
// c_j; for a = 0 it is w0 to the bit, and the result the sphere kernel's,
// sphere_sphere_geometry), the branches s e_i + b_i and t e_j + b_j (for a =
// 0 the sphere's to the bit). Where the axes meet (the distance below
// sqrt(min normal), where 1/dist could overflow and the direction is
// rounding noise) the normal is `crossing` (capsule_crossing_normal).
template <class T>
MIXSTRESS_INLINE ContactGeometry<T> capsule_point_geometry(Vec3<T> w0, Vec3<T> ei, Vec3<T> ej, T s, T t, T ri, T rj, Vec3<T> crossing) {
  const Vec3<T> d = w0 + (s * ei - t * ej);
  const T dist2 = norm2(d), dist = std::sqrt(dist2);
  const bool meet = !(dist2 > std::numeric_limits<T>::min());
  const T inv = T(1) / (meet ? T(1) : dist);
  ContactGeometry<T> g;
  g.normal = {meet ? crossing.x : inv * d.x, meet ? crossing.y : inv * d.y, meet ? crossing.z : inv * d.z};
  g.overlap = ri + rj - dist;
  const T half = T(0.5) * g.overlap;
  g.branch_i = s * ei - (ri - half) * g.normal;
  g.branch_j = t * ej + (rj - half) * g.normal;
  return g;
}

// The closest points of a capsule pair by the slot rule above: the axial
// coordinates (s[k] on i, t[k] on j) of slot k and its weight, 0 if the slot
// holds no point; `parallel`: in the parallel regime (two_point_mode).
// Both regimes are computed and one selected, without branches.
template <class T>
struct CapsulePairPoints {
  T s[2], t[2], weight[2];
  bool parallel;
};

template <class T>
MIXSTRESS_INLINE CapsulePairPoints<T> capsule_pair_points(Vec3<T> w0, Vec3<T> ei, Vec3<T> ej, T ai, T aj, T ri, T rj, bool was_two_point,
                                                          ParallelTolerance<T> tol) {
  const T b = dot(ei, ej), d = dot(ei, w0), e = dot(ej, w0);
  const Vec3<T> n = cross(ei, ej);
  const T q = norm2(n);  // 1 - b^2
  const bool parallel = q < (was_two_point ? tol.leave : tol.enter);
  // Segment j projected on axis i (centre -d, half length aj |b|), clipped
  // to segment i; in the regime, each end of it with the nearest point of j.
  const T half_j = aj * std::abs(b);
  const T lo = std::max(-ai, -d - half_j), hi = std::min(ai, -d + half_j);
  const bool two = parallel && lo < hi;
  // Otherwise the minimum of the convex |w0 + s e_i - t e_j|^2 over the
  // rectangle: the line-line s (or, parallel, the projection of c_j)
  // clamped, then the best t for it clamped, then the best s for that t
  // clamped (Ericson, Real-Time Collision Detection 5.1.9). For parallel
  // axes this ends at the facing ends (a gap), or anywhere in a degenerate
  // interval. The line-line s as ((c_j - c_i) x e_j).n / |n|^2, n = e_i x
  // e_j, not (b e - d) / (1 - b^2): the numerator's rounding is then
  // eps |w0| |n|, not eps |w0|, so s errs by eps |w0| / theta (not /
  // theta^2) and the distance, which varies by theta per unit of s along the
  // valley, by eps |w0|. (Measured with the other form: 1.4e-9 m at 1e-9 rad.)
  const T s_line = q > T(0) ? dot(cross(-w0, ej), n) / (q > T(0) ? q : T(1)) : T(0);
  T s = std::clamp(parallel ? -d : s_line, -ai, ai);
  const T t = std::clamp(e + s * b, -aj, aj);
  s = std::clamp(t * b - d, -ai, ai);
  const T to_hi = std::abs(s - hi), to_lo = std::abs(s - lo);
  const bool in_1 = to_hi < to_lo || (to_hi == to_lo && s > T(0));
  const T w_two = line_contact_weight(hi - lo, ri + rj);
  CapsulePairPoints<T> p;
  p.s[0] = two ? lo : s;
  p.s[1] = two ? hi : s;
  p.t[0] = two ? std::clamp(e + lo * b, -aj, aj) : t;
  p.t[1] = two ? std::clamp(e + hi * b, -aj, aj) : t;
  p.weight[0] = two ? w_two : in_1 ? T(0) : T(1);
  p.weight[1] = two ? w_two : in_1 ? T(1) : T(0);
  p.parallel = parallel;
  return p;
}

// Capsule i (centre ci, unit axis ei, half length ai, radius ri) against
// capsule j. was_two_point: the two_point_mode this function returned for
// the pair last step (false for a new pair).
template <class T>
MIXSTRESS_INLINE CapsuleContacts<T> capsule_capsule(Vec3<T> ci, Vec3<T> ei, T ai, T ri, Vec3<T> cj, Vec3<T> ej, T aj, T rj,
                                                    bool was_two_point, ParallelTolerance<T> tol) {
  CapsuleContacts<T> c{};
  const Vec3<T> w0 = ci - cj;
  const CapsulePairPoints<T> pts = capsule_pair_points(w0, ei, ej, ai, aj, ri, rj, was_two_point, tol);
  const Vec3<T> crossing = capsule_crossing_normal(ei, ej);
  c.two_point_mode = pts.parallel;
  for (int k = 0; k < 2; ++k) {
    if (!(pts.weight[k] > T(0))) continue;
    const ContactGeometry<T> g = capsule_point_geometry(w0, ei, ej, pts.s[k], pts.t[k], ri, rj, crossing);
    c.present[k] = true;
    c.normal[k] = g.normal;
    c.overlap[k] = g.overlap;
    c.point[k] = cj + g.branch_j;
    c.s_i[k] = pts.s[k];
    c.s_j[k] = pts.t[k];
    c.weight[k] = pts.weight[k];
    ++c.count;
  }
  return c;
}

// Whether the surfaces of two capsules are closer than `gap` (m): the exact
// distance of the axis segments (the single closest point: a parallel
// regime never entered) below r_i + r_j + gap. The rods' near-list test.
template <class T>
MIXSTRESS_INLINE bool capsules_within(Vec3<T> ci, Vec3<T> ei, T ai, T ri, Vec3<T> cj, Vec3<T> ej, T aj, T rj, T gap) {
  const Vec3<T> w0 = ci - cj;
  const CapsulePairPoints<T> pts = capsule_pair_points(w0, ei, ej, ai, aj, ri, rj, false, ParallelTolerance<T>{T(-1), T(-1)});
  // One point, in both slots' coordinates.
  const T dist = std::sqrt(norm2(w0 + (pts.s[0] * ei - pts.t[0] * ej)));
  return ri + rj - dist > -gap;
}

// Mass and body-frame principal moments of a solid capsule.
template <class T>
struct CapsuleInertia {
  T mass;   // kg
  T axial;  // kg m^2, about the axis
  T perp;   // kg m^2, about an axis through the centre across it
};

// Cylinder of length 2a plus two hemispheres. A hemisphere of mass m_h has
// (2/5) m_h r^2 about any axis through its base centre (half a sphere's);
// its centroid is 3r/8 from the base, so across the axis about the capsule
// centre (distance a + 3r/8): (2/5) m_h r^2 - m_h (3r/8)^2 + m_h (a + 3r/8)^2
// = m_h ((2/5) r^2 + a^2 + (3/4) a r).
template <class T>
inline CapsuleInertia<T> capsule_inertia(T density_kg_m3, T radius_m, T half_length_m) {
  const T r = radius_m, a = half_length_m;
  const T m_cyl = density_kg_m3 * T(M_PI) * r * r * (T(2) * a);
  const T m_hemi = density_kg_m3 * T(2.0 / 3.0 * M_PI) * r * r * r;
  CapsuleInertia<T> in;
  in.mass = m_cyl + T(2) * m_hemi;
  in.axial = T(0.5) * m_cyl * r * r + T(2) * T(0.4) * m_hemi * r * r;
  in.perp = m_cyl * (T(0.25) * r * r + a * a / T(3)) + T(2) * m_hemi * (T(0.4) * r * r + a * a + T(0.75) * a * r);
  return in;
}

// Volume of the capsule, m^3.
template <class T>
inline T capsule_volume(T radius_m, T half_length_m) {
  return T(M_PI) * radius_m * radius_m * (T(2) * half_length_m + T(4.0 / 3.0) * radius_m);
}
// The same moments for a given mass (kg) instead of a density.
template <class T>
inline CapsuleInertia<T> capsule_inertia_for_mass(T mass_kg, T radius_m, T half_length_m) {
  CapsuleInertia<T> in = capsule_inertia(mass_kg / capsule_volume(radius_m, half_length_m), radius_m, half_length_m);
  in.mass = mass_kg;
  return in;
}

}  // namespace mixstress
