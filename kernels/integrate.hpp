#pragma once
// Velocity Verlet for spheres: half kick with the forces of the current step,
// drift, new forces (which see the half-step velocity, as in LIGGGHTS), half
// kick. Gravity enters the kick as an acceleration. Oriented shapes will
// replace the rotational part of the kick with a quaternion update; the
// translational part is shared.
#include <cstdint>

#include "particle_store.hpp"

namespace mixstress {

template <class T>
void half_kick(ParticleStore<T>& p, T dt, Vec3<T> gravity) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const T h = T(0.5) * dt;
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    p.velocity[i] += h * (p.inv_mass[i] * p.force[i] + gravity);
    p.angular_velocity[i] += (h * p.inv_inertia[i]) * p.torque[i];
  }
}

// Drift; returns the smallest slot whose position left the box [lo, hi] or is
// not finite (or -1). NaN fails every comparison, hence the negated form.
template <class T>
std::int64_t drift(ParticleStore<T>& p, T dt, Vec3<T> lo, Vec3<T> hi) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  std::int64_t bad = n;
#pragma omp parallel for schedule(static) reduction(min : bad)
  for (std::int64_t i = 0; i < n; ++i) {
    const Vec3<T> x = p.position[i] + dt * p.velocity[i];
    p.position[i] = x;
    const bool ok = x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
    if (!ok && i < bad) bad = i;
  }
  return bad < n ? bad : -1;
}

}  // namespace mixstress
