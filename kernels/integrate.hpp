#pragma once
// Velocity Verlet for spheres: half kick with the forces of the current step,
// drift, new forces (which see the half-step velocity, as in LIGGGHTS), half
// kick (the closing kick is fused into the force pass, finish_pass.hpp). Gravity enters the kick as an acceleration. Oriented shapes will
// replace the rotational part of the kick with a quaternion update; the
// translational part is shared.
#include <cstdint>
#include <vector>

#include "parallel.hpp"
#include "particle_store.hpp"

namespace mixstress {

// Half kick of particle i with the force and torque given (the finish pass
// passes the sums it holds in registers).
template <class T>
MIXSTRESS_INLINE void kick_one(const ParticleView<T>& p, std::int64_t i, T half_dt, Vec3<T> gravity, Vec3<T> force,
                               Vec3<T> torque) {
  store_vec(p.velocity, i, load_vec(p.velocity, i) + half_dt * (p.inv_mass[i] * force + gravity));
  store_vec(p.angular_velocity, i, load_vec(p.angular_velocity, i) + (half_dt * p.inv_inertia[i]) * torque);
}

struct DriftStatus {
  std::int64_t bad_slot = -1;  // smallest slot that left the box or is not finite, or -1
  bool rebuild = false;        // some particle moved more than half the skin since the last build
  double max_speed2 = 0;       // m^2/s^2, largest |v|^2 of the drift (bounds the displacement)
};

// Opening half kick and drift of a step, with the two checks every step
// needs folded into the same pass. The checks are reductions (a count and a
// largest displacement) rather than "first bad index", so the loop
// vectorises; the offending slot is looked for only when there is one. NaN
// fails every comparison, hence the negated form of the box test.
template <class T>
DriftStatus kick_drift(ParticleStore<T>& store, T dt, Vec3<T> gravity, Vec3<T> lo, Vec3<T> hi,
                       const std::vector<Vec3<T>>& position_at_build, T skin) {
  const std::int64_t n = static_cast<std::int64_t>(store.size());
  const ParticleView<T> p = view(store);
  const Vec3<T>* __restrict x_build = position_at_build.data();
  const T limit2 = T(0.25) * skin * skin, h = T(0.5) * dt;
  std::int64_t outside = 0;
  T moved2 = 0, speed2 = 0;
#pragma omp parallel for simd schedule(static) if (n >= kParallelMinParticles) reduction(+ : outside) reduction(max : moved2, speed2)
  for (std::int64_t i = 0; i < n; ++i) {
    const Vec3<T> v = load_vec(p.velocity, i) + h * (p.inv_mass[i] * load_vec(p.force, i) + gravity);
    store_vec(p.velocity, i, v);
    store_vec(p.angular_velocity, i, load_vec(p.angular_velocity, i) + (h * p.inv_inertia[i]) * load_vec(p.torque, i));
    const Vec3<T> x = load_vec(p.position, i) + dt * v;
    store_vec(p.position, i, x);
    const T s2 = norm2(v);
    speed2 = s2 > speed2 ? s2 : speed2;
    const bool ok = x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
    outside += ok ? 0 : 1;
    const T d2 = norm2(x - load_vec(x_build, i));
    moved2 = d2 > moved2 ? d2 : moved2;
  }
  DriftStatus status;
  status.rebuild = moved2 > limit2;
  status.max_speed2 = double(speed2);
  if (outside > 0)
    for (std::int64_t i = 0; i < n; ++i) {
      const Vec3<T> x = p.position[i];
      if (!(x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z)) {
        status.bad_slot = i;
        break;
      }
    }
  return status;
}

}  // namespace mixstress
