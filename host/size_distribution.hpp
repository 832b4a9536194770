#pragma once
// The size distribution of a bed of spheres (a normal distribution in
// diameter, truncated) and the diameters drawn from it for a bed mass: data
// only, no engine code (the run file's readers include it).
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "errors.hpp"
#include "random.hpp"

namespace mixstress {

struct SizeDistribution {
  double median_diameter_m = 0.003;
  double span = 0.18;           // (d90 - d10) / d50; 0 = monodisperse
  double truncation_sigma = 3;  // normal in diameter, truncated at +- this many sigma

  double sigma_m() const { return span * median_diameter_m / 2.563; }
  double d_min() const { return median_diameter_m - truncation_sigma * sigma_m(); }
  double d_max() const { return median_diameter_m + truncation_sigma * sigma_m(); }
  void validate() const {
    if (!(median_diameter_m > 0)) throw InputError(fmt::format("median diameter {} m must be positive", median_diameter_m));
    if (!(span >= 0) || span > 1) throw InputError(fmt::format("span {} out of range [0, 1]", span));
    if (!(d_min() > 0))
      throw InputError(
          fmt::format("span {} with truncation {} sigma gives a non-positive smallest diameter {} m", span, truncation_sigma, d_min()));
  }
  double sample(SplitMix64& rng) const {
    if (span == 0) return median_diameter_m;
    for (;;) {
      const double z = rng.normal();
      if (std::abs(z) <= truncation_sigma) return median_diameter_m + z * sigma_m();
    }
  }
};

// Diameters until the bed mass is reached (or a fixed count when count > 0).
inline std::vector<double> draw_diameters(const SizeDistribution& dist, double density_kg_m3, double bed_mass_kg, std::size_t count,
                                          std::uint64_t seed) {
  dist.validate();
  SplitMix64 rng(seed);
  std::vector<double> d;
  double mass = 0;
  while (count > 0 ? d.size() < count : mass < bed_mass_kg) {
    const double x = dist.sample(rng);
    d.push_back(x);
    mass += density_kg_m3 * M_PI / 6 * x * x * x;
  }
  return d;
}

}  // namespace mixstress
