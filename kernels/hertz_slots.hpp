#pragma once
// Hertz-Mindlin slots, as LIGGGHTS `model hertz tangential history` and
// EDEM's Hertz-Mindlin (no slip). Given per pair: Young's moduli E and
// Poisson ratios nu of both materials, restitution e, friction mu_s. With
// R* = r_i r_j / (r_i + r_j) (wall: r_i), m* = m_i m_j / (m_i + m_j)
// (wall: m_i), overlap delta and a = sqrt(R* delta):
//   E* = 1 / ((1 - nu_i^2) / E_i + (1 - nu_j^2) / E_j)
//   G* = 1 / (2 (2 - nu_i)(1 + nu_i) / E_i + 2 (2 - nu_j)(1 + nu_j) / E_j)
//   F_n   = 4/3 E* a delta                    (= 4/3 E* sqrt(R*) delta^1.5)
//   S_n   = 2 E* a,  S_t = 8 G* a
//   beta  = ln e / sqrt(ln^2 e + pi^2)
//   F_n,d = -2 sqrt(5/6) beta sqrt(S_n m*) v_n   (opposes the normal velocity)
//   F_t   = -S_t xi - 2 sqrt(5/6) beta sqrt(S_t m*) v_t, |F_t| <= mu_s |F_n + F_n,d|
// xi is the tangential displacement summed over the contact (history, as the
// linear CoulombHistory: turned onto the tangent plane each step, reset to
// the Coulomb limit on slip). The normal damping is not clipped (as the
// linear slot). The restitution does not depend on the impact speed and is e
// only approximately (test_hertz: 0.4187 for e = 0.42, 0.8999 for 0.9).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "contact_params.hpp"
#include "contact_types.hpp"

namespace mixstress {

// What the user gives per material, SI units.
struct ElasticMaterial {
  double youngs_modulus_Pa = 0;
  double poisson_ratio = 0;
};

inline double effective_youngs_modulus_Pa(const ElasticMaterial& i, const ElasticMaterial& j) {
  return 1 /
         ((1 - i.poisson_ratio * i.poisson_ratio) / i.youngs_modulus_Pa + (1 - j.poisson_ratio * j.poisson_ratio) / j.youngs_modulus_Pa);
}
inline double effective_shear_modulus_Pa(const ElasticMaterial& i, const ElasticMaterial& j) {
  return 1 / (2 * (2 - i.poisson_ratio) * (1 + i.poisson_ratio) / i.youngs_modulus_Pa +
              2 * (2 - j.poisson_ratio) * (1 + j.poisson_ratio) / j.youngs_modulus_Pa);
}
// 2 sqrt(5/6) |beta| for restitution e (beta < 0 for e < 1).
inline double hertz_damping_factor(double e) { return 2 * std::sqrt(5.0 / 6.0) * damping_ratio_from_restitution(e); }

// The contact radius a = sqrt(R* delta) (every Hertz slot needs it; the
// compiler computes it once). Not below 0: lanes past a round's contacts
// hold stale data.
template <class T>
MIXSTRESS_INLINE T hertz_radius(const ContactState<T>& s) {
  return std::sqrt(std::max(s.r_eff * s.overlap, T(0)));
}

// ---- normal slot ---------------------------------------------------------
struct HertzNormal {
  struct Params {
    ElasticMaterial i, j;                      // particle i's material, partner j's (or the wall's)
    double reference_impact_velocity_m_s = 1;  // the contact-time estimate's impact speed
  };
  template <class T>
  struct Constants {
    T four_thirds_e_star;  // Pa
  };
  template <class T, class P>
  static Constants<T> derive(const P& p) {
    return {T(4.0 / 3.0 * effective_youngs_modulus_Pa(p.normal.i, p.normal.j))};
  }
  template <class T>
  MIXSTRESS_INLINE static T force(const Constants<T>& c, const ContactState<T>& s) {
    return c.four_thirds_e_star * hertz_radius(s) * s.overlap;
  }
  // Undamped Hertz contact time at the reference impact speed v0:
  // t_c = 2.94328 delta_max / v0, delta_max = (15 m* v0^2 / (16 E* sqrt(R*)))^(2/5),
  // i.e. 2.868 (m*^2 / (R* E*^2 v0))^(1/5). It falls as v0^(-1/5): a faster
  // impact is shorter, so v0 should be the fastest expected (the damping
  // lengthens it a little).
  template <class P>
  static double contact_time_s(const P& p, double m_eff_kg, double r_eff_m) {
    const double v0 = p.normal.reference_impact_velocity_m_s, e_star = effective_youngs_modulus_Pa(p.normal.i, p.normal.j);
    const double delta_max = std::pow(15 * m_eff_kg * v0 * v0 / (16 * e_star * std::sqrt(r_eff_m)), 0.4);
    return 2.94328 * delta_max / v0;
  }
  template <class P>
  static std::string contact_time_law(const P& p) {
    char s[96];
    std::snprintf(s, sizeof s, "Hertz, undamped, at the reference impact speed %g m/s", p.normal.reference_impact_velocity_m_s);
    return s;
  }
};

// ---- damping slot --------------------------------------------------------
struct HertzDamping {
  struct Params {
    double restitution = 1;  // e in (0, 1]
  };
  template <class T>
  struct Constants {
    T damp_n;  // 2 sqrt(5/6) |beta| sqrt(2 E*): F = -damp_n sqrt(a) sqrt(m*) v_n
  };
  template <class T, class P>
  static Constants<T> derive(const P& p) {
    return {T(hertz_damping_factor(p.damping.restitution) * std::sqrt(2 * effective_youngs_modulus_Pa(p.normal.i, p.normal.j)))};
  }
  template <class T>
  MIXSTRESS_INLINE static T force(const Constants<T>& c, const ContactState<T>& s) {
    return -c.damp_n * std::sqrt(hertz_radius(s)) * s.sqrt_m_eff * s.v_n;
  }
};

// ---- tangential slot -----------------------------------------------------
struct MindlinHistory {
  struct Params {
    double sliding_friction = 0;  // mu_s
    bool damping = true;          // tangential damping with the normal beta
  };
  template <class T>
  struct Constants {
    T eight_g_star;  // Pa: S_t = eight_g_star a
    T damp_t;        // 2 sqrt(5/6) |beta| sqrt(8 G*): c_t = damp_t sqrt(a) sqrt(m*)
    T mu_s;
  };
  static constexpr int history_width = 1;  // Vec3s per contact: xi
  template <class T, class P>
  static Constants<T> derive(const P& p) {
    const double g8 = 8 * effective_shear_modulus_Pa(p.normal.i, p.normal.j);
    return {T(g8), p.tangential.damping ? T(hertz_damping_factor(p.damping.restitution) * std::sqrt(g8)) : T(0),
            T(p.tangential.sliding_friction)};
  }
  template <class T>
  MIXSTRESS_INLINE static Vec3<T> force(const Constants<T>& c, const ContactState<T>& s, T fn_abs, Vec3<T>& xi) {
    const Vec3<T> n = s.n, v_t = s.v_t;
    const T a = hertz_radius(s);
    const T k_t = c.eight_g_star * a;
    xi = xi - dot(xi, n) * n + s.elapsed_s * v_t;  // onto the tangent plane (see CoulombHistory)
    const T damp = c.damp_t * std::sqrt(a) * s.sqrt_m_eff;
    Vec3<T> ft = T(-1) * (k_t * xi + damp * v_t);
    const T limit = c.mu_s * fn_abs;
    const T ft2 = norm2(ft);
    const bool slip = ft2 > limit * limit;
    ft = (slip ? limit / std::sqrt(ft2) : T(1)) * ft;
    xi = select(slip, (T(-1) / k_t) * (ft + damp * v_t), xi);
    return ft;
  }
};

}  // namespace mixstress
