#pragma once
// Contact parameters of the agitated bed (spec, section 3): particle (0),
// impeller steel (1), vessel glass (2), for the linear model (stiffnesses
// per pair) or Hertz-Mindlin (Young's modulus and Poisson ratio per
// material; kernels/hertz_slots.hpp).
#include <string>
#include <type_traits>

#include "simulation.hpp"

namespace mixstress {

enum HareMaterial : int { kParticle = 0, kImpeller = 1, kVessel = 2 };

struct HareContacts {
  std::string model = "linear";         // or "hertz-mindlin" (scene key contact.model)
  double kn_pp = 1.2e5, kt_pp = 9.9e4;  // N/m
  double kn_pi = 8.5e5, kt_pi = 7.0e5;
  double kn_pv = 4.5e5, kt_pv = 3.7e5;
  double restitution = 0.42;
  double sliding_friction = 0.5;
  double rolling_friction = 0.1;
  double density_kg_m3 = 1300;
  // Hertz-Mindlin: the particle's modulus is a reduced one (about the
  // reference's particle-particle stiffness at an overlap of 1 % of the
  // radius), steel and glass their handbook values.
  ElasticMaterial particle{1.5e9, 0.3}, impeller{2.0e11, 0.3}, vessel{6.3e10, 0.22};
  double impact_velocity_m_s = 1;  // the Hertz contact-time estimate's impact speed (time step)
};

inline const char* const kHertzMindlinModel = "hertz-mindlin";

// Is Model the bed's Hertz-Mindlin model (else the linear one)?
template <class Model>
inline constexpr bool is_hertz_model = std::is_same_v<typename Model::NormalSlot, HertzNormal>;

template <class Model>
typename Model::Params hare_pair(const HareContacts& c, int a, int b) {
  typename Model::Params m;
  if constexpr (is_hertz_model<Model>) {
    const ElasticMaterial mat[3] = {c.particle, c.impeller, c.vessel};
    m.normal.i = mat[a];
    m.normal.j = mat[b];
    m.normal.reference_impact_velocity_m_s = c.impact_velocity_m_s;
  } else {
    // The walls' stiffness is the particle-wall pair's (wall-wall pairs never meet).
    const int w = a == kParticle ? b : a;
    const double kn[3] = {c.kn_pp, c.kn_pi, c.kn_pv}, kt[3] = {c.kt_pp, c.kt_pi, c.kt_pv};
    m.normal.stiffness_N_m = kn[w];
    m.tangential.stiffness_N_m = kt[w];
  }
  m.damping.restitution = c.restitution;
  m.tangential.sliding_friction = c.sliding_friction;
  m.rolling.rolling_friction = c.rolling_friction;
  return m;
}

template <class T, class Model>
void set_hare_contacts(Simulation<T, Model>& sim, const HareContacts& c) {
  sim.set_material_name(kParticle, "particle");
  sim.set_material_name(kImpeller, "impeller");
  sim.set_material_name(kVessel, "vessel");
  for (int a = 0; a < 3; ++a)
    for (int b = a; b < 3; ++b) sim.table.set(a, b, hare_pair<Model>(c, a, b));
}

}  // namespace mixstress
