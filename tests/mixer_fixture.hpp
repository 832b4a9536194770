#pragma once
// A small stirred bed in the spec's vessel, for tests that need the whole
// scene (determinism, geometry in use), assembled as the agitated bed and
// bench_mixer assemble theirs (host/mixer_scene.hpp).
#include "host/mixer_scene.hpp"
#include "test_support.hpp"

namespace mixstress::testing {

using BedModel = SpringDashpotFrictionRolling;

// The fixture's scene: the reference vessel and impeller at `rpm`, the
// spec's contacts, a fixed time step.
inline MixerScene small_mixer_scene(double rpm, double dt) {
  MixerScene m;
  m.geometry = MixerGeometry::reference();
  m.geometry.rpm = rpm;
  m.geometry.shaft_top_m = 0.2;
  m.settings.dt_s = dt;
  m.domain_lo_m = {-0.05, -0.05, -0.005};
  m.domain_hi_m = {0.05, 0.05, 0.2};
  return m;
}

// `count` spheres of median 4 mm (span 0.18) on the lattice, impeller turning.
template <class Model = BedModel>
Simulation<double, Model> small_mixer(std::size_t count, double rpm = 78, double dt = 7.5e-7) {
  const MixerScene m = small_mixer_scene(rpm, dt);
  Simulation<double, Model> s(3);
  build_mixer_scene(s, m);
  SizeDistribution dist;
  dist.median_diameter_m = 0.004;
  fill_mixer(s, m, draw_diameters(dist, m.contacts.density_kg_m3, 0, count, 3), 3);
  return s;
}

}  // namespace mixstress::testing
