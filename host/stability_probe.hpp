#pragma once
// Where the integration stops being stable (issue 25, the stability map):
// a pile of spheres in a cylinder under gravity, run for a number
// of steps at a given dt / t_c (forced past the refusal limit), with the
// contact law's restitution, stiffness, friction and rolling friction set.
// Stable: no particle leaves the domain and the mechanical energy (kinetic,
// rotational and gravitational) never rises above its start by more than
// the slack of one radius of height per particle (the springs' stored
// energy, released as the pile settles). A dissipative pile can only lose
// energy; an unstable step makes it grow without bound.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "random.hpp"
#include "simulation.hpp"

namespace mixstress {

struct StabilityCase {
  double restitution = 0.42, stiffness_scale = 1, friction = 0.5, rolling_friction = 0.1;
  double kn_N_m = 1.2e5;  // particle-particle at stiffness_scale 1; the walls 4.5e5
  double offset_m = 0;    // the scene raised this far from the origin (precision far from it)
};

struct StabilityOutcome {
  bool stable = false;
  bool escaped = false;        // a particle left the domain (RunError)
  double energy_rise = 0;      // largest (E - E0) / slack seen
  std::int64_t steps_run = 0;  // until the end or the escape
  double dt_s = 0, contact_time_s = 0;
  std::size_t particles = 0;
  std::int64_t pair_contacts = 0;  // at the last step run: the pile is in contact
};

namespace detail {
inline MaterialPair stability_pair(double kn, double e, double mu, double mu_r) {
  MaterialPair m;
  m.normal.stiffness_N_m = kn;
  m.tangential.stiffness_N_m = 0.825 * kn;
  m.damping.restitution = e;
  m.tangential.sliding_friction = mu;
  m.rolling.rolling_friction = mu_r;
  return m;
}
}  // namespace detail

struct PileSphere {
  Vec3<double> x;
  double r;
};

// The scene: a cylinder of radius 6 mm on a base, the contact law of c.
template <class T>
void stability_scene(Simulation<T, SpringDashpotFrictionRolling>& s, const StabilityCase& c) {
  const double R = 0.006, k = c.kn_N_m * c.stiffness_scale, kw = 4.5e5 * c.stiffness_scale;
  s.set_material_name(0, "particle");
  s.set_material_name(1, "wall");
  s.table.set(0, 0, detail::stability_pair(k, c.restitution, c.friction, c.rolling_friction));
  s.table.set(0, 1, detail::stability_pair(kw, c.restitution, c.friction, c.rolling_friction));
  s.table.set(1, 1, detail::stability_pair(kw, c.restitution, 0, 0));
  const double o = c.offset_m;
  s.set_domain({-R - 0.001, -R - 0.001, o - 0.001}, {R + 0.001, R + 0.001, o + 0.03});
  s.add_wall("base", PlaneWall<T>{{0, 0, T(o)}, {0, 0, 1}}, 1);
  s.add_wall("side", CylinderInsideWall<T>{T(R)}, 1);
}

// ~180 spheres of radius 0.9-1.1 mm from a lattice of spacing 2.2 mm in six
// layers, settled once (the reference law, 0.05 t_c, 0.1 s), so that every
// trial starts from a pile in contact: a pile poured at the trial's law
// would spend the trial falling, contact-free, at the small steps of stiff
// springs.
inline const std::vector<PileSphere>& settled_stability_pile() {
  static const std::vector<PileSphere> pile = [] {
    Simulation<double, SpringDashpotFrictionRolling> s(2);
    stability_scene(s, StabilityCase{});
    SplitMix64 rng(11);
    const double R = 0.006, spacing = 2.2e-3;
    for (int layer = 0; layer < 6; ++layer)
      for (double x = -R + spacing / 2; x < R; x += spacing)
        for (double y = -R + spacing / 2; y < R; y += spacing)
          if (std::hypot(x, y) <= R - spacing / 2)
            s.add_sphere({x, y, spacing * (layer + 0.5)}, {0, 0, 0}, {0, 0, 0}, rng.uniform(0.9e-3, 1.1e-3), 1300, 0);
    s.prepare();
    s.run(std::int64_t(0.1 / s.dt()));
    std::vector<PileSphere> out;
    for (std::size_t i = 0; i < s.particles.size(); ++i) out.push_back({s.particles.position[i], s.particles.radius[i]});
    return out;
  }();
  return pile;
}

// The settled pile at rest under the law of c, precision T.
template <class T>
StabilityOutcome probe_stability(const StabilityCase& c, double dt_over_tc, std::int64_t steps) {
  using Sim = Simulation<T, SpringDashpotFrictionRolling>;
  Sim s(2);
  stability_scene(s, c);
  for (const PileSphere& p : settled_stability_pile())
    s.add_sphere(p.x + Vec3<double>{0, 0, c.offset_m}, {0, 0, 0}, {0, 0, 0}, p.r, 1300, 0);
  SimulationSettings& set = s.edit_settings();
  set.dt_fraction_of_contact_time = dt_over_tc;
  set.force_dt = true;
  s.prepare();
  const auto energy = [&] {
    double e = 0;
    const auto& p = s.particles;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double m = 1 / double(p.inv_mass[i]), I = 1 / double(p.inv_inertia[i]);
      e += 0.5 * m * double(norm2(p.velocity[i])) + 0.5 * I * double(norm2(p.angular_velocity[i])) + 9.81 * m * double(p.position[i].z);
    }
    return e;
  };
  double slack = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) slack += 9.81 / double(s.particles.inv_mass[i]) * double(s.particles.radius[i]);
  StabilityOutcome out;
  out.dt_s = s.dt();
  out.particles = s.particles.size();
  out.contact_time_s = s.contact_time().contact_time_s;
  const double e0 = energy();
  try {
    for (std::int64_t n = 0; n < steps; n += 100) {
      s.run(std::min<std::int64_t>(100, steps - n));
      out.steps_run = std::min(steps, n + 100);
      out.pair_contacts = s.pair_contacts;
      const double rise = (energy() - e0) / slack;
      if (!std::isfinite(rise)) {
        out.energy_rise = INFINITY;
        return out;
      }
      out.energy_rise = std::max(out.energy_rise, rise);
      if (rise > 1) return out;  // past the bound: unstable, no need to watch it grow
    }
  } catch (const RunError&) {
    out.escaped = true;
    return out;
  }
  out.stable = true;
  return out;
}

}  // namespace mixstress
