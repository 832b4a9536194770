#pragma once
// Diagnostics of a simulation's current state, read between steps (not per
// step): kinetic energy, and where the deepest contact is (what the overlap
// guard reports).
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "../kernels/contact_model.hpp"
#include "../kernels/sphere_contact.hpp"
#include "../kernels/wall_forces.hpp"
#include "openmp/deterministic_sum.hpp"

namespace mixstress {

template <class Sim>
double kinetic_energy(const Sim& sim) {
  std::vector<double> scratch;
  const auto& p = sim.particles;
  return deterministic_sum<double>(static_cast<std::int64_t>(p.size()), scratch, [&](std::int64_t i) {
    return 0.5 * norm2(cast<double>(p.velocity[i])) / double(p.inv_mass[i]) +
           0.5 * norm2(cast<double>(p.angular_velocity[i])) / double(p.inv_inertia[i]);
  });
}

struct DeepestContact {
  double overlap_m = 0, relative = 0;  // relative: over the smaller radius of the pair
  std::int32_t id = -1;                // the particle's persistent id (-1: no contact)
  std::string partner;                 // "particle 17" or a wall's name
  Vec3<double> position_m{};           // the particle's centre
};

// The deepest particle-particle or particle-wall contact of the particles'
// current positions (a scan of the neighbour list and every wall piece).
// `p`: the particles, and after them the images a half vessel's lists
// refer to (host/half_turn.hpp).
template <class Sim, class Store>
DeepestContact deepest_contact(const Sim& sim, const Store& p) {
  using T = typename Sim::Real;
  const auto& nl = sim.neighbor_list();
  DeepestContact d;
  auto keep = [&](std::int64_t i, double overlap, double smaller_radius, auto&& partner) {
    if (overlap > d.overlap_m) d = {overlap, overlap / smaller_radius, p.id[i], partner(), cast<double>(p.position[i])};
  };
  for (std::int64_t i = 0; i < static_cast<std::int64_t>(sim.particles.size()); ++i) {
    for (std::int32_t e = nl.upper_offset[i]; e < nl.upper_offset[i + 1]; ++e) {
      const std::int32_t j = nl.upper[e];
      ContactGeometry<T> g;
      if (sphere_sphere_contact(p.position[i], p.radius[i], p.position[j], p.radius[j], g))
        keep(i, double(g.overlap), double(std::min(p.radius[i], p.radius[j])), [&] { return fmt::format("particle {}", p.id[j]); });
    }
    for (const auto& w : sim.walls()) {
      const auto m = sim.motion_of(w);
      std::visit(
          [&](const auto& geo) {
            Vec3<T> nb;
            T ov;
            if (geo.contact(rotate_z(p.position[i], m.cos_theta, -m.sin_theta), p.radius[i], nb, ov))
              keep(i, double(ov), double(p.radius[i]), [&] { return w.name; });
          },
          w.geometry);
    }
  }
  return d;
}

}  // namespace mixstress
