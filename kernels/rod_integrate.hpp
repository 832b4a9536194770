#pragma once
// Velocity Verlet for rods: the translation as the spheres' (kick_one,
// kernels/integrate.hpp: gravity in the kick), the rotation by
// rigid_rotation.hpp's kick of the lab angular momentum and exact free-rotor
// drift, after which the lab angular velocity (what the contact law reads)
// is derived from the orientation and L. Per particle, so any split of the
// particles gives the same bits (ranges on multiples of 8, see
// rotation_kick_range).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "integrate.hpp"
#include "particle_store.hpp"
#include "rigid_rotation.hpp"

namespace mixstress {

template <class T>
RotationView<T> rotation_view(const ParticleView<T>& p) {
  return {p.orientation, p.angular_momentum, p.angular_velocity, p.torque, p.inv_inertia_axial, p.inv_inertia};
}

// What the rods' drift reduces: the count outside the box (or not finite)
// and the largest speed of any axis point, |v| + |omega x e| a (m/s): times
// dt it bounds how far any point of a rod's segment moved, what the lists'
// travel bounds need (a turning rod's ends move though its centre may not;
// a spin about its own axis moves no point of the segment, whose swept
// sphere the capsule is: with |omega| a, the surface rods of a settled bed
// of 20,000 had the near list rebuilt every 7 steps, with |omega x e| a
// every 20).
struct RodDriftSums {
  std::int64_t outside = 0;
  double max_point_speed = 0;
};

// `omp simd` asks for vectors; Clang gives up on the float instantiation
// (its mixed float and double speed) and would warn.
#ifdef __clang__
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wpass-failed"
#endif
// Opening half kick and drift of [first, last).
template <class T>
RodDriftSums rod_kick_drift_range(const ParticleView<T>& p, std::int64_t first, std::int64_t last, T dt, Vec3<T> gravity, Vec3<T> lo,
                                  Vec3<T> hi) {
  const RotationView<T> rv = rotation_view(p);
  RodDriftSums s;
  const T h = T(0.5) * dt;
  std::int64_t outside = 0;
  // The largest speed as the largest bit pattern: the speeds are >= 0 (a
  // NaN above them all, and counted outside), where the integers order as
  // the doubles do, and Clang vectorises an integer maximum, not a
  // floating-point one (not even as an OpenMP simd reduction), which kept
  // the whole loop scalar. `omp simd`: the particle fields do not alias.
  std::int64_t speed_bits = 0;
#pragma omp simd reduction(+ : outside)
  for (std::int64_t i = first; i < last; ++i) {
    store_vec(p.velocity, i, load_vec(p.velocity, i) + h * (p.inv_mass[i] * load_vec(p.force, i) + gravity));
    const Vec3<T> v = load_vec(p.velocity, i);
    const Vec3<T> x = load_vec(p.position, i) + dt * v;
    store_vec(p.position, i, x);
    rotation_kick_drift_one(rv, i, dt);
    const Vec3<T> w = p.angular_velocity[i], e = body_axis(p.orientation[i]);
    const double speed = double(norm(v)) + double(norm(cross(w, e))) * double(p.half_length[i]);
    speed_bits = std::max(speed_bits, std::bit_cast<std::int64_t>(speed));
    const bool ok = x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z && speed == speed;
    outside += ok ? 0 : 1;
  }
  s.outside = outside;
  s.max_point_speed = std::bit_cast<double>(speed_bits);
  return s;
}

// Closing half kick of [first, last) with the complete forces.
template <class T>
void rod_closing_kick_range(const ParticleView<T>& p, std::int64_t first, std::int64_t last, T half_dt, Vec3<T> gravity) {
  const RotationView<T> rv = rotation_view(p);
#pragma omp simd
  for (std::int64_t i = first; i < last; ++i) {
    store_vec(p.velocity, i, load_vec(p.velocity, i) + half_dt * (p.inv_mass[i] * load_vec(p.force, i) + gravity));
    rotation_kick_one(rv, i, half_dt);
  }
}

#ifdef __clang__
#pragma clang diagnostic pop
#endif

}  // namespace mixstress
