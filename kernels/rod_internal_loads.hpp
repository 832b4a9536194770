#pragma once
// Internal loads of a rod (a solid sphero-cylinder) from the loads on it
// (../shared/spec/rod-stresses.md): its contact forces F_k at points p_k
// (arm b_k = p_k - centre) with any contact couples C_k, gravity, and the
// d'Alembert load of its motion, -dm (a_c + alpha x rho + omega x (omega x
// rho)) at rho = s e on the axis, with each slice's own rotary inertia
// (-(J_s alpha + omega x J_s omega), J_s the slice disc's). The
// accelerations a_c and alpha are the rigid body's answer to these very
// loads (Euler's equations with the slice-integrated inertia, which is
// capsule_inertia's), so the rod is in equilibrium to rounding and the cut
// gives the same internal loads from either side.
//
// Sign: the section's resultant R(s), M(s) is that of every load on the
// part s' > s (moments about the section centroid s e); it is what that part
// transmits to the other through the cut, so N = R.e > 0 is tension. A load
// exactly at s counts on the part below.
#include <cmath>
#include <cstdint>
#include <vector>

#include "vec3.hpp"

namespace mixstress {

template <class T>
struct RodPointLoad {
  Vec3<T> force_N;    // on the rod
  Vec3<T> arm_m;      // point of action - rod centre (lab frame)
  Vec3<T> couple_Nm;  // a contact's couple beyond arm x force (rolling resistance), else 0
};

// Moments of the line density over [s0, s1] of the axis, per lambda0 (the
// cylinder's mass per length): m0 = int lambda/lambda0 ds, m1 = ... s ds,
// m2 = ... s^2 ds, k0 = ... r_s^2 ds (r_s the slice radius). The cylinder
// |s| <= a has lambda = lambda0; a cap, at u = |s| - a in [0, r],
// lambda0 (1 - u^2/r^2) with r_s^2 = r^2 - u^2. Exact (polynomials).
template <class T>
struct LineMoments {
  T m0 = 0, m1 = 0, m2 = 0, k0 = 0;
};

namespace detail {
// The upper cap's moments over u in [u0, u1] (s = a + u).
template <class T>
inline LineMoments<T> upper_cap_moments(T u0, T u1, T a, T r) {
  const T r2 = r * r;
  const auto p0 = [&](T u) { return u - u * u * u / (T(3) * r2); };
  const auto p1 = [&](T u) { return u * u / T(2) - u * u * u * u / (T(4) * r2); };
  const auto p2 = [&](T u) { return u * u * u / T(3) - u * u * u * u * u / (T(5) * r2); };
  const auto p3 = [&](T u) { return r2 * u - T(2) * u * u * u / T(3) + u * u * u * u * u / (T(5) * r2); };
  LineMoments<T> m;
  m.m0 = p0(u1) - p0(u0);
  const T q1 = p1(u1) - p1(u0);
  m.m1 = a * m.m0 + q1;
  m.m2 = a * a * m.m0 + T(2) * a * q1 + (p2(u1) - p2(u0));
  m.k0 = p3(u1) - p3(u0);
  return m;
}
}  // namespace detail

template <class T>
inline LineMoments<T> capsule_line_moments(T s0, T s1, T a, T r) {
  LineMoments<T> m;
  const auto clip = [](T x, T lo, T hi) { return x < lo ? lo : (x > hi ? hi : x); };
  // The cylinder.
  const T c0 = clip(s0, -a, a), c1 = clip(s1, -a, a);
  m.m0 = c1 - c0;
  m.m1 = (c1 * c1 - c0 * c0) / T(2);
  m.m2 = (c1 * c1 * c1 - c0 * c0 * c0) / T(3);
  m.k0 = r * r * m.m0;
  // The upper cap, u = s - a.
  const T u0 = clip(s0 - a, T(0), r), u1 = clip(s1 - a, T(0), r);
  if (u1 > u0) {
    const LineMoments<T> c = detail::upper_cap_moments(u0, u1, a, r);
    m.m0 += c.m0, m.m1 += c.m1, m.m2 += c.m2, m.k0 += c.k0;
  }
  // The lower cap, the mirror image (u = -s - a): odd moment m1 changes sign.
  const T l0 = clip(-s1 - a, T(0), r), l1 = clip(-s0 - a, T(0), r);
  if (l1 > l0) {
    const LineMoments<T> c = detail::upper_cap_moments(l0, l1, a, r);
    m.m0 += c.m0, m.m1 -= c.m1, m.m2 += c.m2, m.k0 += c.k0;
  }
  return m;
}

// A rod as the load computation sees it.
template <class T>
struct RodBody {
  Vec3<T> axis;             // unit, lab frame
  T half_length_m;          // a, half the cylindrical part
  T radius_m;               // r
  T mass_kg;                // m
  Vec3<T> omega_rad_s;      // lab angular velocity
  Vec3<T> gravity_m_s2;     // the scene's
  T line_density_kg_m = 0;  // lambda0 (rod_inertial_state sets it)
};

// The d'Alembert state of a rod under its loads: a_c and alpha solve
// m a_c = sum F + m g and J alpha + omega x J omega = sum (b x F + C), with
// J = I_perp (1 - e e^T) + I_axial e e^T from the slices.
template <class T>
struct RodInertialState {
  T line_density_kg_m;  // lambda0
  Vec3<T> accel_m_s2;   // a_c
  Vec3<T> alpha_rad_s2;
  T inertia_perp, inertia_axial;  // kg m^2, across the axis and about it
};

template <class T>
MIXSTRESS_INLINE Vec3<T> axisymmetric_apply(Vec3<T> e, T perp, T axial, Vec3<T> v) {
  return perp * v + ((axial - perp) * dot(e, v)) * e;
}

template <class T>
inline RodInertialState<T> rod_inertial_state(const RodBody<T>& b, const RodPointLoad<T>* loads, std::int64_t n) {
  const T a = b.half_length_m, r = b.radius_m;
  const LineMoments<T> whole = capsule_line_moments(-(a + r), a + r, a, r);
  RodInertialState<T> st;
  st.line_density_kg_m = b.mass_kg / whole.m0;
  st.inertia_perp = st.line_density_kg_m * (whole.m2 + whole.k0 / T(4));
  st.inertia_axial = st.line_density_kg_m * whole.k0 / T(2);
  Vec3<T> f = b.mass_kg * b.gravity_m_s2, tq{0, 0, 0};
  for (std::int64_t k = 0; k < n; ++k) {
    f += loads[k].force_N;
    tq += cross(loads[k].arm_m, loads[k].force_N) + loads[k].couple_Nm;
  }
  st.accel_m_s2 = (T(1) / b.mass_kg) * f;
  const Vec3<T> w = b.omega_rad_s, e = b.axis;
  const Vec3<T> rhs = tq - cross(w, axisymmetric_apply(e, st.inertia_perp, st.inertia_axial, w));
  st.alpha_rad_s2 = axisymmetric_apply(e, T(1) / st.inertia_perp, T(1) / st.inertia_axial, rhs);
  return st;
}

// Resultant force and moment (about s e) of the loads on one part of the
// rod: s' > s (upper = true) or s' <= s.
template <class T>
struct SectionLoads {
  Vec3<T> force_N{0, 0, 0};
  Vec3<T> moment_Nm{0, 0, 0};
};

template <class T>
inline SectionLoads<T> rod_part_loads(const RodBody<T>& b, const RodInertialState<T>& st, const RodPointLoad<T>* loads, std::int64_t n, T s,
                                      bool upper) {
  const Vec3<T> e = b.axis, c = s * e;
  SectionLoads<T> out;
  for (std::int64_t k = 0; k < n; ++k) {
    if ((dot(loads[k].arm_m, e) > s) != upper) continue;
    out.force_N += loads[k].force_N;
    out.moment_Nm += cross(loads[k].arm_m - c, loads[k].force_N) + loads[k].couple_Nm;
  }
  // The distributed load lambda(s') (G - alpha x s'e - omega x (omega x s'e)),
  // G = g - a_c, and the slices' couples.
  const T a = b.half_length_m, r = b.radius_m, lam = st.line_density_kg_m;
  const LineMoments<T> m = upper ? capsule_line_moments(s, a + r, a, r) : capsule_line_moments(-(a + r), s, a, r);
  const Vec3<T> g = b.gravity_m_s2 - st.accel_m_s2, w = b.omega_rad_s;
  const Vec3<T> spin = cross(st.alpha_rad_s2, e) + cross(w, cross(w, e));  // per unit s'
  out.force_N += lam * (m.m0 * g - m.m1 * spin);
  out.moment_Nm += lam * ((m.m1 - s * m.m0) * cross(e, g) - (m.m2 - s * m.m1) * cross(e, spin));
  const T j = lam * m.k0 / T(4);  // slice inertia: J_s = j (1 + e e^T) summed over the part
  const Vec3<T> jw = axisymmetric_apply(e, j, T(2) * j, w);
  out.moment_Nm -= axisymmetric_apply(e, j, T(2) * j, st.alpha_rad_s2) + cross(w, jw);
  return out;
}

// N, V, T, M_b of a section.
template <class T>
struct SectionResultants {
  T axial_N;           // N = R.e, > 0 tension
  Vec3<T> shear_N;     // V = R - N e
  T twist_Nm;          // T = M.e
  Vec3<T> bending_Nm;  // M_b = M - T e
};

template <class T>
MIXSTRESS_INLINE SectionResultants<T> section_resultants(const SectionLoads<T>& l, Vec3<T> e) {
  SectionResultants<T> s;
  s.axial_N = dot(l.force_N, e);
  s.shear_N = l.force_N - s.axial_N * e;
  s.twist_Nm = dot(l.moment_Nm, e);
  s.bending_Nm = l.moment_Nm - s.twist_Nm * e;
  return s;
}

// The surface of a solid circular section of radius r at the unit outward
// direction n (perpendicular to e): normal stress sigma along e and the
// shear stress tau along the circumferential tangent t = e x n (the lateral
// surface is free, so the shear there is tangential). sigma = N/A +
// ((e x M_b).n) r / I: the stresses' moment about the centroid is M_b.
// tau = T r / J + (4/(3A)) V.t: torsion, and the transverse shear as the
// tangential part of Jourawski's 4V/(3A) (zero at the extreme fibre of V's
// direction, 4|V|/(3A) at its neutral axis) *(choice: rod-stresses.md
// leaves the direction to the reader)*.
template <class T>
struct SurfaceStress {
  T sigma_Pa, tau_Pa;
};

// The surface stresses of a section around its circumference, as
// functions of the angle phi from the unit direction u (across e; v = e x u,
// so n(phi) = cos phi u + sin phi v and t(phi) = cos phi v - sin phi u):
// sigma = s0 + sc cos phi + ss sin phi, tau = t0 + tc cos phi + ts sin phi.
template <class T>
struct SectionStress {
  T s0, sc, ss, t0, tc, ts;
  MIXSTRESS_INLINE SurfaceStress<T> at(T cos_phi, T sin_phi) const {
    return {s0 + sc * cos_phi + ss * sin_phi, t0 + tc * cos_phi + ts * sin_phi};
  }
};

template <class T>
MIXSTRESS_INLINE SectionStress<T> section_stress(const SectionResultants<T>& q, Vec3<T> e, Vec3<T> u, T r) {
  const T area = T(M_PI) * r * r, i_bend = area * r * r / T(4), j_polar = T(2) * i_bend;
  const Vec3<T> v = cross(e, u), b = (r / i_bend) * cross(e, q.bending_Nm), shear = (T(4) / (T(3) * area)) * q.shear_N;
  return {q.axial_N / area, dot(b, u), dot(b, v), q.twist_Nm * r / j_polar, dot(shear, v), -dot(shear, u)};
}

// At one unit outward direction n (across e).
template <class T>
MIXSTRESS_INLINE SurfaceStress<T> surface_stress(const SectionResultants<T>& q, Vec3<T> e, Vec3<T> n, T r) {
  return section_stress(q, e, n, r).at(T(1), T(0));
}

// The largest absolute principal stress of the plane state (sigma, tau):
// |sigma|/2 + sqrt((sigma/2)^2 + tau^2).
template <class T>
MIXSTRESS_INLINE T max_abs_principal(SurfaceStress<T> s) {
  const T h = s.sigma_Pa / T(2);
  return std::abs(h) + std::sqrt(h * h + s.tau_Pa * s.tau_Pa);
}

// The angle origin around a section *(choice)*: phi = 0 faces up (lab +z
// projected across the axis), so that profiles averaged over rods mean
// something (a bed loads its rods from above); a vertical rod uses lab +x.
template <class T>
MIXSTRESS_INLINE Vec3<T> section_reference(Vec3<T> e) {
  const Vec3<T> up{0, 0, 1}, east{1, 0, 0};
  Vec3<T> u = up - e.z * e;
  if (norm2(u) < T(1e-12)) u = east - e.x * e;
  return (T(1) / std::sqrt(norm2(u))) * u;
}

// One rod's profile along its cylindrical part: at n_s sections s_j = -a +
// 2a j / (n_s - 1) (an odd n_s puts the centre-plane among them; n_s = 1 is
// the centre-plane alone) N, |V|, T, |M_b|, and at n_phi angles phi_k =
// 2 pi k / n_phi from section_reference the largest absolute principal
// stress. The caller owns the arrays (no allocation here).
template <class T>
struct RodProfileOut {
  T* axial_N;     // n_s
  T* shear_N;     // n_s, |V|
  T* twist_Nm;    // n_s
  T* bending_Nm;  // n_s, |M_b|
  T* stress_Pa;   // n_s x n_phi, by section
};

template <class T>
struct RodProfilePeak {
  T stress_Pa = T(-1);  // the largest over sections and angles
  int section = 0, phi = 0;
};

template <class T>
MIXSTRESS_INLINE T rod_section_position(T half_length_m, int j, int n_s) {
  return n_s > 1 ? -half_length_m + T(2) * half_length_m * T(j) / T(n_s - 1) : T(0);
}

// cos_sin: the n_phi angles' (cos phi_k, sin phi_k), phi_k = 2 pi k / n_phi
// (rod_profile_angles).
template <class T>
inline RodProfilePeak<T> rod_stress_profile(const RodBody<T>& b, const RodPointLoad<T>* loads, std::int64_t n, int n_s, int n_phi,
                                            const T* cos_sin, const RodProfileOut<T>& out) {
  const RodInertialState<T> st = rod_inertial_state(b, loads, n);
  const Vec3<T> e = b.axis, u = section_reference(e);
  RodProfilePeak<T> peak;
  for (int j = 0; j < n_s; ++j) {
    const SectionResultants<T> q =
        section_resultants(rod_part_loads(b, st, loads, n, rod_section_position(b.half_length_m, j, n_s), true), e);
    out.axial_N[j] = q.axial_N;
    out.shear_N[j] = std::sqrt(norm2(q.shear_N));
    out.twist_Nm[j] = q.twist_Nm;
    out.bending_Nm[j] = std::sqrt(norm2(q.bending_Nm));
    const SectionStress<T> c = section_stress(q, e, u, b.radius_m);
    T* row = out.stress_Pa + std::int64_t(j) * n_phi;
    for (int k = 0; k < n_phi; ++k) row[k] = max_abs_principal(c.at(cos_sin[2 * k], cos_sin[2 * k + 1]));
    for (int k = 0; k < n_phi; ++k)
      if (row[k] > peak.stress_Pa) peak = {row[k], j, k};
  }
  return peak;
}

template <class T>
inline void rod_profile_angles(int n_phi, std::vector<T>& cos_sin) {
  cos_sin.resize(2 * std::size_t(n_phi));
  for (int k = 0; k < n_phi; ++k) {
    const double phi = 2 * M_PI * k / n_phi;
    cos_sin[2 * std::size_t(k)] = T(std::cos(phi));
    cos_sin[2 * std::size_t(k) + 1] = T(std::sin(phi));
  }
}

}  // namespace mixstress
