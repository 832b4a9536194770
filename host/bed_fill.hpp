#pragma once
// Filling the vessel: particle sizes from the spec's truncated normal
// distribution, placed without overlap on a loose random lattice above the
// base, then settled under gravity with the impeller at rest.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "errors.hpp"
#include "mixer_geometry.hpp"
#include "random.hpp"
#include "simulation.hpp"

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

// Lattice spacing of place_on_lattice, and the domain height it needs for
// `count` spheres (with a margin for particles thrown up by the blades).
inline double lattice_spacing(double d_max) { return 1.1 * d_max; }
inline double lattice_domain_top(const MixerGeometry& g, double d_max, double count) {
  const double s = lattice_spacing(d_max);
  const double R = g.vessel_radius_m - 0.5 * s, ri = g.inner_radius_m() + 0.5 * s;
  const double per_layer = 0.8 * M_PI * (R * R - ri * ri) / (s * s);  // some lattice points fall on the impeller
  return std::max(0.1, 1.3 * s * (count / per_layer + 2));
}

// Places spheres of the given diameters on a lattice of spacing 1.1 d_max in
// the annulus between the impeller and the vessel wall, layer after layer from
// the base up, each with a random offset that keeps the lattice gaps open.
// Lattice points that touch any wall piece (blades included) are skipped.
template <class T, class Model>
void place_on_lattice(Simulation<T, Model>& sim, const MixerGeometry& g, const std::vector<double>& diameters, double density_kg_m3,
                      int material, std::uint64_t seed) {
  if (diameters.empty()) return;
  const double d_max = *std::max_element(diameters.begin(), diameters.end());
  const double s = lattice_spacing(d_max);
  const double jitter = 0.45 * (s - d_max);
  SplitMix64 rng(seed ^ 0x5bd1e995ULL);
  std::size_t next = 0;
  const T rmax = T(0.5 * d_max);
  auto touches_wall = [&](Vec3<double> x) {
    for (const auto& w : sim.walls()) {
      const RigidMotionZ<T> m = sim.motion_of(w);
      bool hit = false;
      std::visit(
          [&](const auto& geo) {
            Vec3<T> n;
            T ov;
            hit = geo.contact(rotate_z(cast<T>(x), m.cos_theta, -m.sin_theta), rmax, n, ov);
          },
          w.geometry);
      if (hit) return true;
    }
    return false;
  };
  const int nxy = static_cast<int>(std::floor(2 * g.vessel_radius_m / s));
  const double zmax = double(sim.domain_hi().z) - s;
  for (int layer = 0; next < diameters.size(); ++layer) {
    const double z = 0.5 * s + layer * s;
    if (z > zmax)
      throw InputError(fmt::format("the domain top {:.4g} m is too low to place {} particles (placed {})", double(sim.domain_hi().z),
                                   diameters.size(), next));
    for (int iy = 0; iy <= nxy && next < diameters.size(); ++iy)
      for (int ix = 0; ix <= nxy && next < diameters.size(); ++ix) {
        Vec3<double> x{-g.vessel_radius_m + 0.5 * s + ix * s + rng.uniform(-jitter, jitter),
                       -g.vessel_radius_m + 0.5 * s + iy * s + rng.uniform(-jitter, jitter), z + rng.uniform(-jitter, jitter)};
        const double rho = std::hypot(x.x, x.y);
        if (rho > g.vessel_radius_m - 0.5 * s || rho < g.inner_radius_m() + 0.5 * s) continue;
        if (touches_wall(x)) continue;
        sim.add_sphere(x, {0, 0, 0}, {0, 0, 0}, 0.5 * diameters[next], density_kg_m3, material);
        ++next;
      }
  }
}

struct SettleReport {
  double time_s = 0;
  std::int64_t steps = 0;
  double ke_per_particle_J = 0;
  bool converged = false;
  bool interrupted = false;  // stop() said so; the state is consistent and can be saved
};

// Runs with the bodies at rest until the kinetic energy per particle falls
// below the threshold (checked every `check_every` steps) or max_time passes
// since fill_time_s (the time the particles were placed; a settling resumed
// from a saved state passes the original one, and keeps the checks on the
// same steps because they follow the step count). stop() is asked at every
// check.
template <class T, class Model>
SettleReport settle(Simulation<T, Model>& sim, double ke_threshold_J, double max_time_s, std::int64_t check_every = 2000,
                    const std::function<void(const Simulation<T, Model>&, double)>& progress = nullptr, double fill_time_s = 0,
                    const std::function<bool()>& stop = nullptr) {
  std::vector<double> omega;
  for (auto& b : sim.bodies()) {
    omega.push_back(b.omega_rad_s);
    b.omega_rad_s = 0;
  }
  SettleReport r;
  const double t0 = fill_time_s;
  const double n = double(sim.particles.size());
  for (;;) {
    sim.run(check_every);
    r.steps += check_every;
    r.ke_per_particle_J = sim.kinetic_energy() / n;
    if (progress) progress(sim, r.ke_per_particle_J);
    // Do not stop while particles are still falling from the lattice.
    if (sim.time_s - t0 > 0.02 && r.ke_per_particle_J < ke_threshold_J) {
      r.converged = true;
      break;
    }
    if (sim.time_s - t0 >= max_time_s) break;
    if (stop && stop()) {
      r.interrupted = true;
      break;
    }
  }
  r.time_s = sim.time_s - t0;
  for (std::size_t k = 0; k < sim.bodies().size(); ++k) sim.bodies()[k].omega_rad_s = omega[k];
  return r;
}

}  // namespace mixstress
