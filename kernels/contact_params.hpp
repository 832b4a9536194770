#pragma once
// Contact parameters per material pair: what the user gives (stiffness in N/m,
// restitution, friction coefficients) and the constants derived from it once.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace mixstress {

struct MaterialPair {
  double normal_stiffness_N_m = 0;      // k_n
  double tangential_stiffness_N_m = 0;  // k_t
  double restitution = 1;               // e in (0, 1]
  double sliding_friction = 0;          // mu_s
  double rolling_friction = 0;          // mu_r (dimensionless, torque mu_r |F_n| R_eff)
  bool tangential_damping = true;       // viscous tangential damping with the normal ratio
};

// Damping ratio zeta of a linear spring-dashpot that gives restitution e:
// e = exp(-pi zeta / sqrt(1 - zeta^2)).
inline double damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

// Constants used by the pointwise force functions. Damping coefficients are
// c = damp * sqrt(m_eff), with damp = 2 zeta sqrt(k), because the effective
// mass differs between pairs of a polydisperse bed.
template <class T>
struct PairConstants {
  T k_n, k_t;        // N/m
  T inv_k_t;         // m/N
  T damp_n, damp_t;  // N s/m per sqrt(kg)
  T mu_s, mu_r;
};

template <class T>
PairConstants<T> derive(const MaterialPair& m) {
  const double zeta = damping_ratio_from_restitution(m.restitution);
  PairConstants<T> c;
  c.k_n = T(m.normal_stiffness_N_m);
  c.k_t = T(m.tangential_stiffness_N_m);
  c.inv_k_t = m.tangential_stiffness_N_m > 0 ? T(1 / m.tangential_stiffness_N_m) : T(0);
  c.damp_n = T(2 * zeta * std::sqrt(m.normal_stiffness_N_m));
  c.damp_t = m.tangential_damping ? T(2 * zeta * std::sqrt(m.tangential_stiffness_N_m)) : T(0);
  c.mu_s = T(m.sliding_friction);
  c.mu_r = T(m.rolling_friction);
  return c;
}

// Symmetric table over materials; entry (a, b) == (b, a).
template <class T>
struct PairTable {
  int materials = 0;
  std::vector<PairConstants<T>> constants;
  std::vector<MaterialPair> given;

  explicit PairTable(int n = 0) : materials(n), constants(std::size_t(n) * n), given(std::size_t(n) * n) {}
  void set(int a, int b, const MaterialPair& m) {
    given[a * materials + b] = given[b * materials + a] = m;
    constants[a * materials + b] = constants[b * materials + a] = derive<T>(m);
  }
  const PairConstants<T>& operator()(int a, int b) const { return constants[a * materials + b]; }
  const MaterialPair& pair(int a, int b) const { return given[a * materials + b]; }
};

// Duration of a linear spring-dashpot contact, pi / omega_d, for effective mass m_eff.
inline double contact_time_s(const MaterialPair& m, double m_eff_kg) {
  const double zeta = damping_ratio_from_restitution(m.restitution);
  const double w0 = std::sqrt(m.normal_stiffness_N_m / m_eff_kg);
  return M_PI / (w0 * std::sqrt(1 - zeta * zeta));
}

}  // namespace mixstress
