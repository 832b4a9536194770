#pragma once
// The loose lattice a bed is filled from: its spacing and the domain height
// it needs (geometry only; the placement itself is bed_fill.hpp's).
#include <algorithm>
#include <cmath>

#include "mixer_geometry.hpp"

namespace mixstress {

// Lattice spacing of place_on_lattice, and the domain height it needs for
// `count` spheres (with a margin for particles thrown up by the blades).
inline double lattice_spacing(double d_max) { return 1.1 * d_max; }
inline double lattice_domain_top(const MixerGeometry& g, double d_max, double count) {
  const double s = lattice_spacing(d_max);
  const double R = g.vessel_radius_m - 0.5 * s, ri = g.inner_radius_m() + 0.5 * s;
  const double per_layer = 0.8 * M_PI * (R * R - ri * ri) / (s * s);  // some lattice points fall on the impeller
  return std::max(0.1, 1.3 * s * (count / per_layer + 2));
}

}  // namespace mixstress
