#pragma once
// A small bed of 4 mm spheres in the spec's vessel with a coarse step and a
// quick settling (about 2,000 spheres at 0.087 kg): the tests' agitated bed.
#include <filesystem>

#include "host/bed_config.hpp"

namespace mixstress::testing {

inline BedConfig small_bed_config(const std::filesystem::path& settled_dir, double mass_kg = 0.087) {
  BedConfig c;
  c.bed_mass_kg = mass_kg;
  c.sizes.median_diameter_m = 0.004;
  c.dt_s = 0;
  c.dt_over_tc = 0.1;
  c.settle_ke_J = 1e-7;
  c.settle_max_s = 0.3;
  c.settled_dir = settled_dir.string();
  return c;
}

}  // namespace mixstress::testing
