#pragma once
// Small scenes shared by the physics tests.
#include <omp.h>

#include <cstring>

#include "host/simulation.hpp"

namespace mixstress::testing {

inline constexpr double kDensity = 1300;  // kg/m^3, paracetamol

// Same size and the same bits (for the determinism and restart tests).
template <class V>
bool same_bits(const V& a, const V& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

inline double sphere_mass(double r) { return kDensity * 4.0 / 3.0 * M_PI * r * r * r; }

inline MaterialPair pair_params(double kn, double e, double mu = 0, double mu_r = 0, double kt_ratio = 0.825) {
  MaterialPair m;
  m.normal_stiffness_N_m = kn;
  m.tangential_stiffness_N_m = kn * kt_ratio;
  m.restitution = e;
  m.sliding_friction = mu;
  m.rolling_friction = mu_r;
  return m;
}

// One particle material (0) and one wall material (1), same parameters.
template <class T, class Model>
Simulation<T, Model> make_sim(const MaterialPair& pp, const MaterialPair& pw, Vec3<double> lo, Vec3<double> hi) {
  Simulation<T, Model> s(2);
  s.set_material_name(0, "particle");
  s.set_material_name(1, "wall");
  s.table.set(0, 0, pp);
  s.table.set(0, 1, pw);
  s.table.set(1, 1, pw);
  s.set_domain(lo, hi);
  return s;
}

}  // namespace mixstress::testing
