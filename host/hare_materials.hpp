#pragma once
// Contact parameters of the agitated bed (spec, section 3): particle (0),
// impeller steel (1), vessel glass (2), for the linear model (stiffnesses
// per pair) or Hertz-Mindlin (Young's modulus and Poisson ratio per
// material; kernels/hertz_slots.hpp).
#include <string>
#include <type_traits>

#include "hare_contacts.hpp"
#include "simulation.hpp"

namespace mixstress {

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
