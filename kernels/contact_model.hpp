#pragma once
// Contact force models composed from fixed slots: normal spring, normal
// damping, tangential law, rolling resistance. A scene picks the slots once,
// as template arguments, so the pair loop contains only the physics it uses.
//
// Sign conventions: `normal` points from the partner j to the particle i, the
// overlap is positive, branch vectors run from each centre to the contact
// point, v_rel is the velocity of i's material point at the contact minus
// j's, and every result is what acts on i (j receives the opposite force).
#include "contact_params.hpp"
#include "vec3.hpp"

namespace mixstress {

template <class T>
struct ContactGeometry {
  Vec3<T> normal;    // unit, j -> i
  T overlap;         // m, > 0
  Vec3<T> branch_i;  // m, contact point - centre of i
  Vec3<T> branch_j;  // m, contact point - centre of j (wall: unused)
};

template <class T>
struct ContactKinematics {
  Vec3<T> v_rel;        // m/s at the contact point
  Vec3<T> w_rel;        // rad/s, w_i - w_j
  T sqrt_m_eff;         // sqrt(kg): the dampers scale with sqrt(m_eff), so only the root is needed
  T r_eff;              // m, rolling radius
  T inv_inertia_sum;    // 1/(kg m^2), 1/I_i + 1/I_j (wall: 1/I_i)
};

template <class T>
struct ContactResult {
  Vec3<T> force_i;     // N
  Vec3<T> torque_i;    // N m about the centre of i
  Vec3<T> torque_j;    // N m about the centre of j
};

// ---- normal slot ---------------------------------------------------------
struct LinearSpring {
  template <class T> MIXSTRESS_INLINE static T force(const PairConstants<T>& c, T overlap) { return c.k_n * overlap; }
};

// ---- damping slot --------------------------------------------------------
// Not clipped: the force may turn tensile at the end of a contact, which is
// what makes the restitution exactly exp(-pi zeta / sqrt(1 - zeta^2)).
struct ViscousDamping {
  template <class T> MIXSTRESS_INLINE static T force(const PairConstants<T>& c, T sqrt_m_eff, T v_normal) {
    return -c.damp_n * sqrt_m_eff * v_normal;
  }
};
struct NoDamping {
  template <class T> MIXSTRESS_INLINE static T force(const PairConstants<T>&, T, T) { return T(0); }
};

// ---- tangential slot -----------------------------------------------------
// Linear spring on the accumulated tangential displacement xi (kept across
// steps), turned onto the current tangent plane, capped by Coulomb friction
// mu_s |F_n|; on slip the spring is reset to the limit.
struct CoulombHistory {
  static constexpr bool has_history = true;
  template <class T>
  MIXSTRESS_INLINE static Vec3<T> force(const PairConstants<T>& c, Vec3<T> n, Vec3<T> v_t, T sqrt_m_eff, T fn_abs, T dt, Vec3<T>& xi) {
    // Onto the current tangent plane by projection: the length changes by a
    // factor cos(theta) per step, theta = rotation of the normal in one step
    // (~1e-5 rad here, so ~1e-11), which is below what a rescale (a square
    // root and a division on the critical path) would be worth.
    xi = xi - dot(xi, n) * n + dt * v_t;
    const T damp = c.damp_t * sqrt_m_eff;
    Vec3<T> ft = T(-1) * (c.k_t * xi + damp * v_t);
    const T limit = c.mu_s * fn_abs;
    const T ft2 = norm2(ft);
    // Selects, not a branch (see `select`); the scale 1 of a sticking
    // contact is exact.
    const bool slip = ft2 > limit * limit;
    ft = (slip ? limit / std::sqrt(ft2) : T(1)) * ft;
    xi = select(slip, (-c.inv_k_t) * (ft + damp * v_t), xi);
    return ft;
  }
};
struct Frictionless {
  static constexpr bool has_history = false;
  template <class T>
  static Vec3<T> force(const PairConstants<T>&, Vec3<T>, Vec3<T>, T, T, T, Vec3<T>&) { return {0, 0, 0}; }
};

// ---- rolling slot --------------------------------------------------------
// Constant directional torque mu_r |F_n| R_eff against the relative rolling
// angular velocity (its tangential part), limited so that within one step it
// can at most stop the relative rolling, never reverse it.
struct RollingConstantTorque {
  template <class T>
  MIXSTRESS_INLINE static Vec3<T> torque(const PairConstants<T>& c, Vec3<T> n, Vec3<T> w_rel, T fn_abs, T r_eff, T inv_i_sum, T dt) {
    const Vec3<T> w_roll = w_rel - dot(w_rel, n) * n;
    const T w2 = norm2(w_roll);
    // The torque that stops the rolling in one step is |w| / (dt inv_i_sum);
    // compare squares so the capped case needs no square root. Selects, not
    // branches (see `select`).
    const T m = c.mu_r * fn_abs * r_eff;
    const T stop_factor = T(1) / (dt * inv_i_sum);
    const T factor = m * m >= w2 * stop_factor * stop_factor ? -stop_factor : -m / std::sqrt(w2);
    return select(w2 > T(0), factor * w_roll, Vec3<T>{0, 0, 0});
  }
};
struct NoRolling {
  template <class T>
  static Vec3<T> torque(const PairConstants<T>&, Vec3<T>, Vec3<T>, T, T, T, T) { return {0, 0, 0}; }
};

template <class Normal, class Damping, class Tangential, class Rolling>
struct ContactModel {
  static constexpr bool has_history = Tangential::has_history;

  template <class T>
  MIXSTRESS_INLINE static ContactResult<T> evaluate(const PairConstants<T>& c, const ContactGeometry<T>& g,
                                   const ContactKinematics<T>& k, T dt, Vec3<T>& xi) {
    const Vec3<T> n = g.normal;
    const T vn = dot(k.v_rel, n);
    const Vec3<T> v_t = k.v_rel - vn * n;
    const T fn = Normal::force(c, g.overlap) + Damping::force(c, k.sqrt_m_eff, vn);
    const T fn_abs = std::abs(fn);
    const Vec3<T> ft = Tangential::force(c, n, v_t, k.sqrt_m_eff, fn_abs, dt, xi);
    const Vec3<T> f = fn * n + ft;
    const Vec3<T> m_roll = Rolling::torque(c, n, k.w_rel, fn_abs, k.r_eff, k.inv_inertia_sum, dt);
    ContactResult<T> r;
    r.force_i = f;
    r.torque_i = cross(g.branch_i, f) + m_roll;
    r.torque_j = cross(g.branch_j, T(-1) * f) - m_roll;
    return r;
  }
};

// The models the scenes use.
using SpringDashpotFrictionRolling = ContactModel<LinearSpring, ViscousDamping, CoulombHistory, RollingConstantTorque>;
using SpringDashpotFriction = ContactModel<LinearSpring, ViscousDamping, CoulombHistory, NoRolling>;
using SpringDashpot = ContactModel<LinearSpring, ViscousDamping, Frictionless, NoRolling>;
using ElasticSpring = ContactModel<LinearSpring, NoDamping, Frictionless, NoRolling>;

}  // namespace mixstress
