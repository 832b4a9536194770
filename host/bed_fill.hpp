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
#include "fill_lattice.hpp"
#include "mixer_geometry.hpp"
#include "random.hpp"
#include "simulation.hpp"
#include "size_distribution.hpp"

namespace mixstress {

// Places spheres of the given diameters on a lattice of spacing 1.1 d_max in
// the annulus between the impeller and the vessel wall, layer after layer from
// the base up, each with a random offset that keeps the lattice gaps open.
// Lattice points that touch any wall piece (blades included) are skipped,
// and with `keep` those it refuses (a half vessel's: outside the half, or
// so close to the seam that a sphere would touch its image). An opaque
// call: inlined, GCC contracted the placement's arithmetic differently
// and the whole vessel's fills moved in the last bits.
template <class T, class Model>
void place_on_lattice(Simulation<T, Model>& sim, const MixerGeometry& g, const std::vector<double>& diameters, double density_kg_m3,
                      int material, std::uint64_t seed, const std::function<bool(Vec3<double>)>& keep = nullptr) {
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
        if (keep && !keep(x)) continue;
        if (touches_wall(x)) continue;
        sim.add_sphere(x, {0, 0, 0}, {0, 0, 0}, 0.5 * diameters[next], density_kg_m3, material);
        ++next;
      }
  }
}

// A half vessel's lattice points (place_on_lattice's `keep`): in the half,
// at least half a spacing from the seam.
inline std::function<bool(Vec3<double>)> half_vessel_lattice(const HalfTurnPeriodic& h, double spacing_m) {
  const double c = std::cos(h.direction_rad), s = std::sin(h.direction_rad), clear = 0.5 * spacing_m;
  return [=](Vec3<double> x) { return x.x * c + x.y * s >= clear; };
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
