#pragma once
// A synthetic bed for tests and the render benchmark: n spheres of one radius
// on a hexagonal-ish lattice in the annulus between the hub and the vessel
// wall, from the base up, clear of the blades' swept band (z up to the blade
// top) only where the caller wants (`above_m`). Stress values are the caller's.
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

#include "host/mixer_geometry.hpp"

namespace mixstress::render {

struct SyntheticBed {
  std::vector<double> position_m, radius_m;  // 3n, n
};

inline SyntheticBed synthetic_bed(const MixerGeometry& g, std::size_t n, double radius_m, double above_m = 0) {
  SyntheticBed b;
  const double d = 2 * radius_m, R = g.vessel_radius_m - radius_m, r_in = g.inner_radius_m() + radius_m;
  if (!(R > r_in)) throw std::invalid_argument("synthetic_bed: spheres of this radius do not fit between the hub and the vessel wall");
  for (int layer = 0; b.radius_m.size() < n; ++layer) {
    const std::size_t before = b.radius_m.size();
    const double z = above_m + radius_m + layer * d * 0.82;
    const double off = (layer % 2) * 0.5 * d;
    for (double y = -R + off; y <= R && b.radius_m.size() < n; y += d * 0.87)
      for (double x = -R + off + ((int(std::lround((y + R) / (d * 0.87))) % 2) * 0.5 * d); x <= R && b.radius_m.size() < n; x += d) {
        const double rr = std::hypot(x, y);
        if (rr > R || rr < r_in) continue;
        b.position_m.insert(b.position_m.end(), {x, y, z});
        b.radius_m.push_back(radius_m);
      }
    // (A layer that takes none would be followed by others that take none.)
    if (b.radius_m.size() == before) throw std::invalid_argument("synthetic_bed: no sphere of this radius fits in a layer");
  }
  return b;
}

}  // namespace mixstress::render
