#pragma once
// The agitated bed's vessel and impeller from its inputs: the particles the
// fill will draw, the domain's top that their loose lattice needs, and the
// geometry with the shaft up to that top (for the run and its pictures).
#include <cmath>

#include "bed_config.hpp"
#include "fill_lattice.hpp"
#include "mixer_geometry.hpp"

namespace mixstress {

// The particles the fill will draw, from the mean particle mass (E[d^3] of
// the normal distribution).
inline double expected_particle_count(const BedConfig& c) {
  const double dm = c.sizes.median_diameter_m, sig = c.sizes.sigma_m();
  const double mean_mass = c.contacts.density_kg_m3 * M_PI / 6 * dm * (dm * dm + 3 * sig * sig);
  return c.bed_mass_kg / mean_mass;
}

// Room for the loose lattice the fill starts from.
inline double bed_domain_top(const BedConfig& c) { return lattice_domain_top(c.geometry, c.sizes.d_max(), expected_particle_count(c) + 1); }

inline MixerGeometry bed_geometry(const BedConfig& c) {
  MixerGeometry g = c.geometry;
  g.blade = c.blade == "flat" ? BladeShape::flat : BladeShape::retreat_curve;
  g.shaft_top_m = bed_domain_top(c);
  return g;
}

}  // namespace mixstress
