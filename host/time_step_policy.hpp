#pragma once
// The time step of a scene: given, or a fraction of the shortest contact
// time of any pair that can occur; refused above the stability limit unless
// the user forces it. The contact time of a pair comes from the contact law
// (the model's estimate at the lightest particles, e.g. pi / omega_d for
// the linear spring-dashpot, the Hertz time at a reference impact speed).
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "../kernels/vec3.hpp"
#include "errors.hpp"

namespace mixstress {

struct SimulationSettings {
  double dt_s = 0;  // > 0: given; else dt_fraction_of_contact_time * t_c
  double dt_fraction_of_contact_time = 0.05;
  double max_dt_fraction = 0.2;      // dt above max_dt_fraction * t_c is refused ...
  bool force_dt = false;             // ... unless forced
  double skin_m = 0;                 // > 0: given; else 0.1 x largest diameter
  double near_shell_fraction = 0.1;  // near-list shell / skin, in (0, 1] (kernels/near_list.hpp)
  Vec3<double> gravity_m_s2{0, 0, -9.81};
  int history_slots = 16;  // contact history slots per particle (used across rebuilds)
};

struct ContactTimeReport {
  double contact_time_s = 0;  // shortest contact of any pair present
  std::string pair;           // which pair it is
  std::string law;            // which estimate (Model::contact_time_law)
};

// The lightest particle of a material (and its radius): the shortest
// contacts are its.
struct LightestParticle {
  double mass_kg = std::numeric_limits<double>::infinity();
  double radius_m = 0;
};

// The shortest contact among the pairs that can occur: the lightest particle
// of each material against each other material and each wall.
// `pair_time(a, b, m_eff_kg, r_eff_m)` is the law's contact time of
// materials a, b and `law(a, b)` names its estimate; `name(m)` a
// material's name; walls: (name, material) of each piece.
template <class PairTime, class Law, class Name, class Walls>
ContactTimeReport shortest_contact_time(const std::vector<LightestParticle>& lightest, PairTime&& pair_time, Law&& law, Name&& name,
                                        const Walls& walls) {
  const int materials = static_cast<int>(lightest.size());
  ContactTimeReport r;
  r.contact_time_s = std::numeric_limits<double>::infinity();
  auto consider = [&](int a, int b, double m_eff, double r_eff, auto&& what) {
    const double tc = pair_time(a, b, m_eff, r_eff);
    if (tc < r.contact_time_s) {
      r.contact_time_s = tc;
      r.pair = what();
      r.law = law(a, b);
    }
  };
  for (int a = 0; a < materials; ++a) {
    const LightestParticle pa = lightest[a];
    if (!std::isfinite(pa.mass_kg)) continue;
    for (int b = a; b < materials; ++b) {
      const LightestParticle pb = lightest[b];
      if (std::isfinite(pb.mass_kg))
        consider(a, b, pa.mass_kg * pb.mass_kg / (pa.mass_kg + pb.mass_kg), pa.radius_m * pb.radius_m / (pa.radius_m + pb.radius_m),
                 [&] { return fmt::format("particle-particle ({}-{})", name(a), name(b)); });
    }
    for (const auto& w : walls)
      consider(a, w.material, pa.mass_kg, pa.radius_m,
               [&] { return fmt::format("particle-wall ({}-{}, {})", name(a), name(w.material), w.name); });
  }
  return r;
}

// The step the settings ask for; refused above the limit unless forced.
inline double choose_time_step(const SimulationSettings& s, const ContactTimeReport& tc) {
  const double dt = s.dt_s > 0 ? s.dt_s : s.dt_fraction_of_contact_time * tc.contact_time_s;
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError(fmt::format("time step {} s must be positive", dt));
  const double limit = s.max_dt_fraction * tc.contact_time_s;
  if (dt > limit && !s.force_dt)
    throw InputError(
        fmt::format("time step {:.4g} s exceeds the stability limit {:.4g} s = {} x contact time {:.4g} s ({}) of the "
                    "{} pair (dt/t_c = {:.3f}); choose a smaller dt or force it",
                    dt, limit, s.max_dt_fraction, tc.contact_time_s, tc.law, tc.pair, dt / tc.contact_time_s));
  return dt;
}

}  // namespace mixstress
