#pragma once
// Contact parameters of the agitated bed (spec, section 3): particle (0),
// impeller steel (1), vessel glass (2).
#include "simulation.hpp"

namespace mixstress {

enum HareMaterial : int { kParticle = 0, kImpeller = 1, kVessel = 2 };

struct HareContacts {
  double kn_pp = 1.2e5, kt_pp = 9.9e4;      // N/m
  double kn_pi = 8.5e5, kt_pi = 7.0e5;
  double kn_pv = 4.5e5, kt_pv = 3.7e5;
  double restitution = 0.42;
  double sliding_friction = 0.5;
  double rolling_friction = 0.1;
  double density_kg_m3 = 1300;
};

template <class T, class Model>
void set_hare_contacts(Simulation<T, Model>& sim, const HareContacts& c) {
  auto pair = [&](double kn, double kt) {
    MaterialPair m;
    m.normal_stiffness_N_m = kn;
    m.tangential_stiffness_N_m = kt;
    m.restitution = c.restitution;
    m.sliding_friction = c.sliding_friction;
    m.rolling_friction = c.rolling_friction;
    return m;
  };
  sim.set_material_name(kParticle, "particle");
  sim.set_material_name(kImpeller, "impeller");
  sim.set_material_name(kVessel, "vessel");
  sim.table.set(kParticle, kParticle, pair(c.kn_pp, c.kt_pp));
  sim.table.set(kParticle, kImpeller, pair(c.kn_pi, c.kt_pi));
  sim.table.set(kParticle, kVessel, pair(c.kn_pv, c.kt_pv));
  // Wall-wall pairs never meet; fill them so the table is complete.
  sim.table.set(kImpeller, kImpeller, pair(c.kn_pi, c.kt_pi));
  sim.table.set(kImpeller, kVessel, pair(c.kn_pi, c.kt_pi));
  sim.table.set(kVessel, kVessel, pair(c.kn_pv, c.kt_pv));
}

}  // namespace mixstress
