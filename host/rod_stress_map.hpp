#pragma once
// Where in the vessel the high stresses are, as maps: of the rod-samples in
// each bin, how many are above the tail threshold (the conditional chance of
// a high stress there) and how many there are in all. Two maps: the vessel
// (r, z) over all heights, and the base layer (centre below one diameter)
// in (angle ahead of the blade behind, r), which shows the blade's wake.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "mixer_geometry.hpp"
#include "rod_mixer.hpp"
#include "rod_stress_sampler.hpp"

namespace mixstress {

struct RodStressMap {
  std::string x_name, y_name;            // with units, e.g. "r [mm]"
  std::vector<double> x_edges, y_edges;  // in the names' units
  std::vector<std::int64_t> all, high;   // per bin, row-major: y (rows) then x
  std::size_t nx() const { return x_edges.size() - 1; }
  std::size_t ny() const { return y_edges.size() - 1; }
  // NaN where a bin holds fewer than min_samples rod-samples.
  std::vector<double> high_fraction(std::int64_t min_samples = 50) const {
    std::vector<double> f(all.size(), std::nan(""));
    for (std::size_t k = 0; k < all.size(); ++k)
      if (all[k] >= min_samples) f[k] = double(high[k]) / double(all[k]);
    return f;
  }
};

namespace detail {
inline std::vector<double> even_edges(double lo, double hi, std::size_t n) {
  std::vector<double> e(n + 1);
  for (std::size_t i = 0; i <= n; ++i) e[i] = lo + (hi - lo) * double(i) / double(n);
  return e;
}
inline void add_to_map(RodStressMap& m, double x, double y, bool high) {
  const auto bin = [](const std::vector<double>& e, double v) -> long {
    if (!(v >= e.front()) || v > e.back()) return -1;
    return std::min<long>(long(e.size()) - 2, long(std::upper_bound(e.begin(), e.end(), v) - e.begin()) - 1);
  };
  const long i = bin(m.x_edges, x), j = bin(m.y_edges, y);
  if (i < 0 || j < 0) return;
  const std::size_t k = std::size_t(j) * m.nx() + std::size_t(i);
  ++m.all[k];
  m.high[k] += high;
}
}  // namespace detail

// The vessel map: r in 12 bins across the vessel, z in bins of one rod
// diameter up to the highest rod-sample's centre.
inline RodStressMap vessel_stress_map(const std::vector<RodStressPeak>& peaks, const std::vector<VesselPlace>& places, double threshold_Pa,
                                      const MixerGeometry& g, double diameter_m) {
  RodStressMap m;
  m.x_name = "r [mm]", m.y_name = "z [mm]";
  double top = diameter_m;
  for (const VesselPlace& p : places) top = std::max(top, p.z_m);
  const std::size_t nz = std::size_t(std::ceil(top / diameter_m));
  m.x_edges = detail::even_edges(0, g.vessel_radius_m * 1e3, 12);
  m.y_edges = detail::even_edges(0, double(nz) * diameter_m * 1e3, nz);
  m.all.assign(m.nx() * m.ny(), 0);
  m.high.assign(m.all.size(), 0);
  for (std::size_t k = 0; k < peaks.size(); ++k)
    detail::add_to_map(m, places[k].r_m * 1e3, places[k].z_m * 1e3, peaks[k].stress_Pa > threshold_Pa);
  return m;
}

// The base-layer map: the angle ahead of the blade behind in 12 bins of its
// sector, r in 12 bins; rod-samples with their centre below one diameter.
inline RodStressMap base_stress_map(const std::vector<RodStressPeak>& peaks, const std::vector<VesselPlace>& places, double threshold_Pa,
                                    const MixerGeometry& g, double diameter_m) {
  RodStressMap m;
  m.x_name = "angle ahead of the blade [deg]", m.y_name = "r [mm]";
  m.x_edges = detail::even_edges(0, 360.0 / g.blade_count, 12);
  m.y_edges = detail::even_edges(0, g.vessel_radius_m * 1e3, 12);
  m.all.assign(m.nx() * m.ny(), 0);
  m.high.assign(m.all.size(), 0);
  for (std::size_t k = 0; k < peaks.size(); ++k)
    if (places[k].z_m < diameter_m)
      detail::add_to_map(m, places[k].ahead_rad * 180 / M_PI, places[k].r_m * 1e3, peaks[k].stress_Pa > threshold_Pa);
  return m;
}

// The map as a text table: per bin the high fraction in percent ("." for
// bins with fewer than 50 rod-samples), the highest row first.
inline std::string stress_map_table(const RodStressMap& m, const std::string& title) {
  const std::vector<double> f = m.high_fraction();
  std::string o = fmt::format("  {} (per cent of the rod-samples in each bin above the tail threshold; rows {}, columns {}):\n", title,
                              m.y_name, m.x_name);
  o += fmt::format("  {:>9}", "");
  for (std::size_t i = 0; i < m.nx(); ++i) o += fmt::format(" {:>5.3g}", 0.5 * (m.x_edges[i] + m.x_edges[i + 1]));
  o += "\n";
  for (std::size_t j = m.ny(); j-- > 0;) {
    o += fmt::format("  {:>9.3g}", 0.5 * (m.y_edges[j] + m.y_edges[j + 1]));
    for (std::size_t i = 0; i < m.nx(); ++i) {
      const double v = f[j * m.nx() + i];
      o += std::isnan(v) ? fmt::format(" {:>5}", ".") : fmt::format(" {:>5.1f}", 100 * v);
    }
    o += "\n";
  }
  return o;
}

}  // namespace mixstress
