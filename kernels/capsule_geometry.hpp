#pragma once
// Contact geometry of sphero-cylinders (capsules, the rod particles): the
// axis segment c + s e, s in [-a, a] (e unit, a = L_c / 2), swept by a
// sphere of radius r. a = 0 is a sphere and gives the sphere formulas.
// Pure functions of plain values: no allocation, no virtual calls.
#include <algorithm>
#include <cmath>
#include <limits>

#include "sphere_contact.hpp"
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
// a unit vector is below 0.58 in magnitude).
template <class T>
inline Vec3<T> capsule_crossing_normal(Vec3<T> ei, Vec3<T> ej) {
  Vec3<T> c = cross(ei, ej);
  if (!(norm2(c) > std::numeric_limits<T>::min())) {
    const Vec3<T> h = std::abs(ei.x) < T(0.58) ? Vec3<T>{1, 0, 0} : std::abs(ei.y) < T(0.58) ? Vec3<T>{0, 1, 0} : Vec3<T>{0, 0, 1};
    c = cross(ei, h);
  }
  return (T(1) / norm(c)) * c;
}

// Fills slot k from the closest points s on i and t on j: the sphere pair
// at those points. The offset is w0 + (s e_i - t e_j), not P_i - P_j: for
// a = 0 it is w0 = c_i - c_j to the bit, and sphere_sphere_geometry on it
// is then the sphere kernel's result.
template <class T>
MIXSTRESS_INLINE void capsule_slot(CapsuleContacts<T>& c, int k, Vec3<T> w0, Vec3<T> cj, Vec3<T> ei, Vec3<T> ej, T s, T t, T ri, T rj) {
  const Vec3<T> d = w0 + (s * ei - t * ej);
  ContactGeometry<T> g = sphere_sphere_geometry(d, ri, rj);
  // Below sqrt(min normal) 1/dist could overflow; the direction is rounding
  // noise there anyway.
  const T dist = ri + rj - g.overlap;
  if (!(dist * dist > std::numeric_limits<T>::min())) {
    g.normal = capsule_crossing_normal(ei, ej);
    g.branch_j = (rj - T(0.5) * g.overlap) * g.normal;
  }
  c.present[k] = true;
  c.normal[k] = g.normal;
  c.overlap[k] = g.overlap;
  c.point[k] = cj + t * ej + g.branch_j;
  c.s_i[k] = s;
  c.s_j[k] = t;
}

// Capsule i (centre ci, unit axis ei, half length ai, radius ri) against
// capsule j. was_two_point: the two_point_mode this function returned for
// the pair last step (false for a new pair).
template <class T>
MIXSTRESS_INLINE CapsuleContacts<T> capsule_capsule(Vec3<T> ci, Vec3<T> ei, T ai, T ri, Vec3<T> cj, Vec3<T> ej, T aj, T rj,
                                                    bool was_two_point, ParallelTolerance<T> tol) {
  CapsuleContacts<T> c{};
  const Vec3<T> w0 = ci - cj;
  const T b = dot(ei, ej);
  const T d = dot(ei, w0);
  const T e = dot(ej, w0);
  const T q = norm2(cross(ei, ej));  // 1 - b^2
  const bool parallel = q < (was_two_point ? tol.leave : tol.enter);
  c.two_point_mode = parallel;
  // Segment j projected on axis i (centre -d, half length aj |b|), clipped
  // to segment i.
  const T half_j = aj * std::abs(b);
  const T lo = std::max(-ai, -d - half_j), hi = std::min(ai, -d + half_j);
  if (parallel && lo < hi) {
    // Each interval end, with the nearest point of j to it.
    const T w = line_contact_weight(hi - lo, ri + rj);
    capsule_slot(c, 0, w0, cj, ei, ej, lo, std::clamp(e + lo * b, -aj, aj), ri, rj);
    capsule_slot(c, 1, w0, cj, ei, ej, hi, std::clamp(e + hi * b, -aj, aj), ri, rj);
    c.count = 2;
    c.weight[0] = c.weight[1] = w;
    return c;
  }
  // Minimum of the convex |w0 + s e_i - t e_j|^2 over the rectangle: the
  // line-line s (or, parallel, the projection of c_j) clamped, then the best
  // t for it clamped, then the best s for that t clamped (Ericson, Real-Time
  // Collision Detection 5.1.9). For parallel axes this ends at the facing
  // ends (a gap), or anywhere in a degenerate interval.
  // The line-line s as ((c_j - c_i) x e_j).n / |n|^2, n = e_i x e_j, not
  // (b e - d) / (1 - b^2): the numerator's rounding is then eps |w0| |n|,
  // not eps |w0|, so s errs by eps |w0| / theta (not / theta^2) and the
  // distance, which varies by theta per unit of s along the valley, by
  // eps |w0|. (Measured with the other form: 1.4e-9 m at 1e-9 rad.)
  const Vec3<T> n = cross(ei, ej);
  const T s_line = q > T(0) ? dot(cross(cj - ci, ej), n) / q : T(0);
  T s = std::clamp(parallel ? -d : s_line, -ai, ai);
  const T t = std::clamp(e + s * b, -aj, aj);
  s = std::clamp(t * b - d, -ai, ai);
  const T to_hi = std::abs(s - hi), to_lo = std::abs(s - lo);
  const int k = to_hi < to_lo || (to_hi == to_lo && s > T(0)) ? 1 : 0;
  capsule_slot(c, k, w0, cj, ei, ej, s, t, ri, rj);
  c.count = 1;
  c.weight[k] = T(1);
  return c;
}

// Whether the surfaces of two capsules are closer than `gap` (m): the exact
// distance of the axis segments (the single closest point: a parallel
// regime never entered) below r_i + r_j + gap. The rods' near-list test.
template <class T>
MIXSTRESS_INLINE bool capsules_within(Vec3<T> ci, Vec3<T> ei, T ai, T ri, Vec3<T> cj, Vec3<T> ej, T aj, T rj, T gap) {
  const CapsuleContacts<T> c = capsule_capsule(ci, ei, ai, ri, cj, ej, aj, rj, false, ParallelTolerance<T>{T(-1), T(-1)});
  const int k = c.present[0] ? 0 : 1;
  return c.overlap[k] > -gap;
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
