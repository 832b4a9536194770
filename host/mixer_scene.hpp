#pragma once
// The mixer scene assembled in one place for the agitated bed, bench_mixer
// and the tests: the vessel and impeller as wall pieces (add_mixer), the
// contact parameters, the engine's settings, the domain, and the particles
// on the fill lattice. The callers differ only in the MixerScene they pass.
#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <vector>

#include "bed_config.hpp"
#include "bed_fill.hpp"
#include "hare_materials.hpp"
#include "mixer_geometry.hpp"
#include "simulation.hpp"

namespace mixstress {

// Adds the vessel (base, wall) and the impeller (one rotating body) to the
// simulation. Returns the impeller's body index. Materials: `vessel_material`
// for base and wall, `impeller_material` for hub, shaft and blades.
// Sim: either engine (Simulation, RodSimulation).
template <class Sim>
int add_mixer(Sim& sim, const MixerGeometry& g, int vessel_material, int impeller_material) {
  using T = typename Sim::Real;
  validate(g);
  sim.add_wall("base", PlaneWall<T>{{0, 0, 0}, {0, 0, 1}}, vessel_material);
  sim.add_wall("vessel wall", CylinderInsideWall<T>{T(g.vessel_radius_m)}, vessel_material);
  const int body = sim.add_body("impeller", g.omega_rad_s());
  const T z0 = T(g.blade_bottom_m), z1 = T(g.blade_top_m), h = T(0.5 * g.blade_thickness_m);
  if (g.hub_radius_m > 0) sim.add_wall("hub", DiscPrism<T>::make(DiscShape<T>{0, 0, T(g.hub_radius_m)}, z0, z1), impeller_material, body);
  sim.add_wall("shaft", DiscPrism<T>::make(DiscShape<T>{0, 0, T(g.shaft_radius_m)}, T(g.shaft_bottom_m), T(g.shaft_top_m)),
               impeller_material, body);
  for (int b = 0; b < g.blade_count; ++b) {
    const BladeLayout l = blade_layout(g, b);
    const std::string name = fmt::format("blade {}", b + 1);
    if (l.shape == BladeShape::flat) {
      sim.add_wall(name, RectanglePrism<T>::make(RectangleShape<T>::make(T(l.turn_rad), T(l.u_start_m), T(l.u_end_m), h), z0, z1),
                   impeller_material, body);
    } else {
      ArcBandShape<T> s{T(l.centre_x_m), T(l.centre_y_m), T(l.arc_radius_m), h, T(l.a_start_rad), T(l.a_end_rad)};
      sim.add_wall(name, ArcBandPrism<T>::make(s, z0, z1), impeller_material, body);
    }
  }
  return body;
}

// The mixer of add_mixer as a half vessel (host/half_turn.hpp): each piece's
// image after half a turn, in add_mixer's order (base, wall, hub, shaft,
// blades; blade b turns into blade b + count / 2). `direction_rad`: the
// half simulated is the one this direction points into.
inline HalfTurnPeriodic mixer_half_turn(const MixerGeometry& g, double direction_rad) {
  if (g.blade_count % 2 != 0)
    throw InputError(
        fmt::format("a half vessel needs an even number of blades (it is the same after half a turn); the impeller has {}", g.blade_count));
  HalfTurnPeriodic h;
  h.direction_rad = direction_rad;
  const int fixed = g.hub_radius_m > 0 ? 4 : 3;  // base, wall, (hub,) shaft: their own images
  for (int k = 0; k < fixed; ++k) h.piece_image.push_back(k);
  for (int b = 0; b < g.blade_count; ++b) h.piece_image.push_back(fixed + (b + g.blade_count / 2) % g.blade_count);
  return h;
}

// Everything the scene is built from besides the particles.
struct MixerScene {
  MixerGeometry geometry;  // shaft_top_m: the domain's top
  HareContacts contacts;
  SimulationSettings settings;
  Vec3<double> domain_lo_m{}, domain_hi_m{};  // set_mixer_domain, or a box of the caller's
};

// The vessel with `margin_m` of room around its wall and below its base, up
// to the shaft's top.
inline void set_mixer_domain(MixerScene& s, double margin_m) {
  const double r = s.geometry.vessel_radius_m + margin_m;
  s.domain_lo_m = {-r, -r, -margin_m};
  s.domain_hi_m = {r, r, s.geometry.shaft_top_m};
}

// Materials, settings, domain, vessel and impeller; the impeller's body index.
template <class T, class Model>
int build_mixer_scene(Simulation<T, Model>& sim, const MixerScene& s) {
  set_hare_contacts(sim, s.contacts);
  sim.edit_settings() = s.settings;
  sim.set_domain(s.domain_lo_m, s.domain_hi_m);
  return add_mixer(sim, s.geometry, kVessel, kImpeller);
}

// The particles (of the scene's density) on the loose lattice, clear of
// every wall piece; the caller prepares the simulation when it is ready.
template <class T, class Model>
void fill_mixer(Simulation<T, Model>& sim, const MixerScene& s, const std::vector<double>& diameters_m, std::uint64_t seed) {
  place_on_lattice(sim, s.geometry, diameters_m, s.contacts.density_kg_m3, kParticle, seed);
}

// Every input of a scene that changes how it evolves, for the key of a
// cached state: the geometry, the contact parameters (each key of the
// agitated bed's [contact] table and the density, so a parameter added
// there is in this key too), the settings and the domain. Not the near-list
// shell: the forces do not depend on it (docs/ARCHITECTURE.md, near list).
inline std::string mixer_scene_key(const MixerScene& s) {
  const MixerGeometry& g = s.geometry;
  std::string key =
      fmt::format("vessel={} blade={} blades={} hub={} root={} tip={} z={}..{} t={} psi={} shaft={} shaft_z={}..{} rpm={}",
                  g.vessel_radius_m, int(g.blade), g.blade_count, g.hub_radius_m, g.blade_root_radius_m, g.tip_radius_m, g.blade_bottom_m,
                  g.blade_top_m, g.blade_thickness_m, g.tip_angle_deg, g.shaft_radius_m, g.shaft_bottom_m, g.shaft_top_m, g.rpm);
  BedConfig c;
  c.contacts = s.contacts;
  for (const auto& p : bed_params())
    if (p.section == "contact" || &p.ref(c) == &c.contacts.density_kg_m3) key += fmt::format(" {}.{}={}", p.section, p.key, p.ref(c));
  const SimulationSettings& e = s.settings;
  key += fmt::format(" dt={} dt_over_tc={} max_dt_over_tc={} force_dt={} skin={} gravity={},{},{} history_slots={}", e.dt_s,
                     e.dt_fraction_of_contact_time, e.max_dt_fraction, e.force_dt, e.skin_m, e.gravity_m_s2.x, e.gravity_m_s2.y,
                     e.gravity_m_s2.z, e.history_slots);
  key += fmt::format(" domain={},{},{}..{},{},{}", s.domain_lo_m.x, s.domain_lo_m.y, s.domain_lo_m.z, s.domain_hi_m.x, s.domain_hi_m.y,
                     s.domain_hi_m.z);
  return key;
}

}  // namespace mixstress
