#pragma once
// The linear slots (the reference model SpringDashpotFrictionRolling and its
// reductions): linear spring, viscous damping from the restitution,
// Coulomb-capped linear tangential spring, constant directional rolling
// torque, and the slots that do nothing. Each slot: `Params` (given, SI),
// `Constants<T>` and `derive<T>(model params)` (once per pair),
// the pointwise function over a ContactState, and for the normal slot the
// contact-time estimate of the time-step policy.
#include <cmath>
#include <string>

#include "contact_params.hpp"
#include "contact_types.hpp"

namespace mixstress {

// ---- normal slot ---------------------------------------------------------
struct ViscousDampingParams {
  double restitution = 1;  // e in (0, 1]
};
// Damping ratio of the model's damping slot (0 without damping).
inline double damping_ratio_of(const ViscousDampingParams& p) { return damping_ratio_from_restitution(p.restitution); }
inline double damping_ratio_of(const NoParams&) { return 0; }

struct LinearSpring {
  struct Params {
    double stiffness_N_m = 0;  // k_n
  };
  template <class T>
  struct Constants {
    T k_n;  // N/m
  };
  template <class T, class P>
  static Constants<T> derive(const P& p) {
    return {T(p.normal.stiffness_N_m)};
  }
  template <class T>
  MIXSTRESS_INLINE static T force(const Constants<T>& c, const ContactState<T>& s) {
    return c.k_n * s.overlap;
  }
  // Duration of a linear spring-dashpot contact, pi / omega_d, for effective
  // mass m_eff (the radius does not enter).
  template <class P>
  static double contact_time_s(const P& p, double m_eff_kg, double /*r_eff_m*/) {
    const double zeta = damping_ratio_of(p.damping);
    const double w0 = std::sqrt(p.normal.stiffness_N_m / m_eff_kg);
    return M_PI / (w0 * std::sqrt(1 - zeta * zeta));
  }
  template <class P>
  static std::string contact_time_law(const P&) {
    return "linear spring-dashpot";
  }
};

// ---- damping slot --------------------------------------------------------
// Not clipped: the force may turn tensile at the end of a contact, which is
// what makes the restitution exactly exp(-pi zeta / sqrt(1 - zeta^2)).
// Coefficient c = damp sqrt(m_eff), damp = 2 zeta sqrt(k_n), because the
// effective mass differs between pairs of a polydisperse bed.
struct ViscousDamping {
  using Params = ViscousDampingParams;
  template <class T>
  struct Constants {
    T damp_n;  // N s/m per sqrt(kg)
  };
  template <class T, class P>
  static Constants<T> derive(const P& p) {
    const double zeta = damping_ratio_of(p.damping);
    return {T(2 * zeta * std::sqrt(p.normal.stiffness_N_m))};
  }
  template <class T>
  MIXSTRESS_INLINE static T force(const Constants<T>& c, const ContactState<T>& s) {
    return -c.damp_n * s.sqrt_m_eff * s.v_n;
  }
};
struct NoDamping : EmptySlot {
  template <class T>
  MIXSTRESS_INLINE static T force(const Constants<T>&, const ContactState<T>&) {
    return T(0);
  }
};

// ---- tangential slot -----------------------------------------------------
// Linear spring on the accumulated tangential displacement xi (kept across
// steps), turned onto the current tangent plane, capped by Coulomb friction
// mu_s |F_n|; on slip the spring is reset to the limit. Damping with the
// normal slot's ratio: damp_t = 2 zeta sqrt(k_t).
struct CoulombHistory {
  struct Params {
    double stiffness_N_m = 0;     // k_t
    double sliding_friction = 0;  // mu_s
    bool damping = true;          // viscous tangential damping with the normal ratio
  };
  template <class T>
  struct Constants {
    T k_t;      // N/m
    T inv_k_t;  // m/N
    T damp_t;   // N s/m per sqrt(kg)
    T mu_s;
  };
  static constexpr int history_width = 1;  // Vec3s per contact: xi
  template <class T, class P>
  static Constants<T> derive(const P& p) {
    const double kt = p.tangential.stiffness_N_m, zeta = damping_ratio_of(p.damping);
    return {T(kt), kt > 0 ? T(1 / kt) : T(0), p.tangential.damping ? T(2 * zeta * std::sqrt(kt)) : T(0), T(p.tangential.sliding_friction)};
  }
  template <class T>
  MIXSTRESS_INLINE static Vec3<T> force(const Constants<T>& c, const ContactState<T>& s, T fn_abs, Vec3<T>& xi) {
    const Vec3<T> n = s.n, v_t = s.v_t;
    // Onto the current tangent plane by projection: the length changes by a
    // factor cos(theta) per step, theta = rotation of the normal in one step
    // (~1e-5 rad here, so ~1e-11), which is below what a rescale (a square
    // root and a division on the critical path) would be worth.
    xi = xi - dot(xi, n) * n + s.elapsed_s * v_t;
    const T damp = c.damp_t * s.sqrt_m_eff;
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
// Coulomb slip without history ("tangential history off"; LAMMPS
// GRANULAR's linear_nohistory): no spring, only the history law's dashpot
// capped by friction, F_t = -min(mu_s |F_n|, c_t |v_t|) v_t / |v_t|, with
// c_t = 2 zeta sqrt(k_t m_eff). A contact that does not slide carries no
// tangential force: nothing holds a particle still on a slope, and without
// damping (e = 1) there is no friction at all. What it saves is the
// contact's history (none kept, none carried).
struct CoulombSlip {
  using Params = CoulombHistory::Params;  // the stiffness sets the dashpot
  template <class T>
  struct Constants {
    T damp_t;  // N s/m per sqrt(kg)
    T mu_s;
  };
  static constexpr int history_width = 0;
  template <class T, class P>
  static Constants<T> derive(const P& p) {
    const auto h = CoulombHistory::derive<T>(p);  // the same dashpot (and its `damping` switch)
    return {h.damp_t, h.mu_s};
  }
  template <class T>
  MIXSTRESS_INLINE static Vec3<T> force(const Constants<T>& c, const ContactState<T>& s, T fn_abs, Vec3<T>&) {
    const Vec3<T> ft = T(-1) * (c.damp_t * s.sqrt_m_eff) * s.v_t;
    const T limit = c.mu_s * fn_abs;
    const T ft2 = norm2(ft);
    return (ft2 > limit * limit ? limit / std::sqrt(ft2) : T(1)) * ft;  // a select, as in CoulombHistory
  }
};
struct Frictionless : EmptySlot {
  static constexpr int history_width = 0;
  template <class T>
  static Vec3<T> force(const Constants<T>&, const ContactState<T>&, T, Vec3<T>&) {
    return {0, 0, 0};
  }
};

// ---- rolling slot --------------------------------------------------------
// Constant directional torque mu_r |F_n| R_eff against the relative rolling
// angular velocity (its tangential part), limited so that within one step it
// can at most stop the relative rolling, never reverse it.
struct RollingConstantTorque {
  struct Params {
    double rolling_friction = 0;  // mu_r (dimensionless, torque mu_r |F_n| R_eff)
  };
  template <class T>
  struct Constants {
    T mu_r;
  };
  template <class T, class P>
  static Constants<T> derive(const P& p) {
    return {T(p.rolling.rolling_friction)};
  }
  template <class T>
  MIXSTRESS_INLINE static Vec3<T> torque(const Constants<T>& c, const ContactState<T>& s, T fn_abs) {
    const Vec3<T> n = s.n;
    const Vec3<T> w_roll = s.w_rel - dot(s.w_rel, n) * n;
    const T w2 = norm2(w_roll);
    // The torque that stops the rolling in one step is |w| / (dt inv_i_sum);
    // compare squares so the capped case needs no square root. Selects, not
    // branches (see `select`).
    const T m = c.mu_r * fn_abs * s.r_eff;
    const T stop_factor = T(1) / (s.step_s * s.inv_inertia_sum);
    const T factor = m * m >= w2 * stop_factor * stop_factor ? -stop_factor : -m / std::sqrt(w2);
    return select(w2 > T(0), factor * w_roll, Vec3<T>{0, 0, 0});
  }
};
struct NoRolling : EmptySlot {
  template <class T>
  static Vec3<T> torque(const Constants<T>&, const ContactState<T>&, T) {
    return {0, 0, 0};
  }
};

}  // namespace mixstress
