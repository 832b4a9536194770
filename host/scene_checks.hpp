#pragma once
// The input checks the sphere and rod engines share (host/simulation.hpp,
// host/rod_simulation.hpp): the domain, a new particle's values, the list
// settings. Each refusal names the value and its limit.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdint>
#include <stdexcept>

#include "../kernels/particle_store.hpp"
#include "../kernels/vec3.hpp"
#include "errors.hpp"
#include "time_step_policy.hpp"

namespace mixstress {

inline void check_domain(Vec3<double> lo, Vec3<double> hi) {
  if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
    throw InputError(
        fmt::format("domain: upper corner ({}, {}, {}) m must exceed lower corner ({}, {}, {}) m", hi.x, hi.y, hi.z, lo.x, lo.y, lo.z));
}

template <class T>
bool inside_box(Vec3<T> x, Vec3<T> lo, Vec3<T> hi) {
  return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
}

// A new particle (id) of `adder` ("add_sphere", "add_rod") in the box
// [lo, hi] (has_domain: set), of a scene with `materials` materials.
template <class T>
void check_new_particle(const char* adder, std::int32_t id, Vec3<double> x, Vec3<double> v, Vec3<double> w, double radius_m, double mass,
                        double density_kg_m3, int material, int materials, bool has_domain, Vec3<T> lo, Vec3<T> hi) {
  if (!has_domain) throw InputError(fmt::format("{}: set the domain before adding particles", adder));
  if (!(radius_m > 0) || !std::isfinite(radius_m))
    throw InputError(fmt::format("particle {}: radius {} m must be positive and finite", id, radius_m));
  if (!(mass > 0) || !std::isfinite(mass))
    throw InputError(fmt::format("particle {}: mass {} kg (density {} kg/m^3) must be positive and finite", id, mass, density_kg_m3));
  if (material < 0 || material >= materials)
    throw InputError(fmt::format("particle {}: unknown material {} (the scene has materials 0..{})", id, material, materials - 1));
  if (!is_finite(x) || !is_finite(v) || !is_finite(w))
    throw InputError(
        fmt::format("particle {}: non-finite state: position ({}, {}, {}) m, velocity ({}, {}, {}) m/s, "
                    "angular velocity ({}, {}, {}) rad/s",
                    id, x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z));
  if (!inside_box(cast<T>(x), lo, hi))
    throw InputError(fmt::format("particle {}: position ({}, {}, {}) m is outside the domain [{}, {}] x [{}, {}] x [{}, {}] m", id, x.x,
                                 x.y, x.z, lo.x, hi.x, lo.y, hi.y, lo.z, hi.z));
}

// What both engines hold from their setting up: the settings (fixed once
// the engine is prepared) and the domain.
template <class T>
class SceneSetup {
 public:
  // The settings are read when the simulation is prepared; changed after
  // that, they would silently do nothing, so that is refused.
  const SimulationSettings& settings() const { return settings_; }
  SimulationSettings& edit_settings() {
    if (prepared_) throw std::logic_error("the simulation settings are fixed once it is prepared (first step or prepare())");
    return settings_;
  }

  // The box no particle may leave (the cell grid spans it).
  void set_domain(Vec3<double> lo, Vec3<double> hi) {
    check_domain(lo, hi);
    lo_ = cast<T>(lo);
    hi_ = cast<T>(hi);
    has_domain_ = true;
  }
  Vec3<T> domain_lo() const { return lo_; }
  Vec3<T> domain_hi() const { return hi_; }

  // A particle (at `slot`) that has left the domain at `time_s`, step `step`.
  [[noreturn]] void report_escape(const ParticleStore<T>& p, std::int64_t slot, double time_s, std::int64_t step) const {
    const Vec3<T> x = p.position[slot], v = p.velocity[slot];
    throw RunError(
        fmt::format("particle {} left the domain at t = {:.6g} s (step {}): position ({:.6g}, {:.6g}, {:.6g}) m, "
                    "velocity ({:.6g}, {:.6g}, {:.6g}) m/s; domain [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] x [{:.6g}, "
                    "{:.6g}] m",
                    p.id[slot], time_s, step, x.x, x.y, x.z, v.x, v.y, v.z, lo_.x, hi_.x, lo_.y, hi_.y, lo_.z, hi_.z));
  }

  // The settings a saved state was made with (before it is loaded).
  void set_history_slots_of_saved_state(int slots) {
    prepared_ = false;
    settings_.history_slots = slots;
  }

 protected:
  SimulationSettings settings_;
  Vec3<T> lo_{0, 0, 0}, hi_{0, 0, 0};
  bool has_domain_ = false, prepared_ = false;
};

// The precision's resolution where the scene is: the spacing of T at the
// domain's farthest coordinate from the origin must be at most 5e-4 of the
// smallest radius. A pile of 0.9-1.1 mm spheres in float (docs/stability.md)
// keeps its energy bounded up to 3.9 m from the origin (spacing 2.6e-4 of
// the smallest radius; the energy rises by 9 % of its bound) and goes
// unstable 10 m from it (1.1e-3): its overlaps are no longer resolved.
template <class T>
void check_precision(Vec3<T> lo, Vec3<T> hi, T smallest_radius_m) {
  using std::abs;
  const T far = std::max({abs(lo.x), abs(lo.y), abs(lo.z), abs(hi.x), abs(hi.y), abs(hi.z)});
  const T spacing = std::nextafter(far, std::numeric_limits<T>::infinity()) - far;
  if (spacing > T(5e-4) * smallest_radius_m)
    throw InputError(
        fmt::format("{} precision: the domain reaches {:.4g} m from the origin, where its numbers are {:.3g} m apart, more than "
                    "5e-4 of the smallest radius ({:.4g} m): contact overlaps are not resolved there; use double precision or "
                    "place the scene near the origin",
                    sizeof(T) == 4 ? "single" : "double", double(far), double(spacing), double(smallest_radius_m)));
}

// The lists' settings; a rod scene needs two history slots per pair.
inline void check_list_settings(const SimulationSettings& s, int min_history_slots) {
  if (s.history_slots < min_history_slots || s.history_slots > 64)
    throw InputError(fmt::format("history slots {} out of range [{}, 64]", s.history_slots, min_history_slots));
  if (!(s.near_shell_fraction > 0 && s.near_shell_fraction <= 1))
    throw InputError(fmt::format("near-list shell fraction {} out of range (0, 1]", s.near_shell_fraction));
}

}  // namespace mixstress
