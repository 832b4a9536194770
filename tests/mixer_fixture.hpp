#pragma once
// A small stirred bed in the spec's vessel, for tests that need the whole
// scene (determinism, geometry in use).
#include "host/bed_fill.hpp"
#include "host/hare_materials.hpp"
#include "host/mixer_geometry.hpp"
#include "test_support.hpp"

namespace mixstress::testing {

using BedModel = SpringDashpotFrictionRolling;

// `count` spheres of median 4 mm (span 0.18) on the lattice, impeller turning.
inline Simulation<double, BedModel> small_mixer(std::size_t count, double rpm = 78, double dt = 7.5e-7) {
  Simulation<double, BedModel> s(3);
  set_hare_contacts(s, HareContacts{});
  s.edit_settings().dt_s = dt;
  MixerGeometry g = MixerGeometry::reference();
  g.rpm = rpm;
  g.shaft_top_m = 0.2;
  s.set_domain({-0.05, -0.05, -0.005}, {0.05, 0.05, 0.2});
  add_mixer(s, g, kVessel, kImpeller);
  SizeDistribution dist;
  dist.median_diameter_m = 0.004;
  place_on_lattice(s, g, draw_diameters(dist, 1300, 0, count, 3), 1300, kParticle, 3);
  return s;
}

}  // namespace mixstress::testing
