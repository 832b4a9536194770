#pragma once
// Unit quaternion for oriented particles (rods). Spheres carry none; the
// store keeps the field empty unless the scene has an oriented shape.
#include "vec3.hpp"

namespace mixstress {

template <class T>
struct Quat {
  T w, x, y, z;  // w + xi + yj + zk
};

template <class T>
inline Quat<T> identity_quat() {
  return {T(1), T(0), T(0), T(0)};
}

template <class T>
inline Quat<T> operator*(Quat<T> a, Quat<T> b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

template <class T>
inline Quat<T> normalized(Quat<T> q) {
  const T s = T(1) / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}

// Rotates a body-frame vector into the lab frame.
template <class T>
inline Vec3<T> rotate(Quat<T> q, Vec3<T> v) {
  const Vec3<T> u{q.x, q.y, q.z};
  const Vec3<T> t = T(2) * cross(u, v);
  return v + q.w * t + cross(u, t);
}

}  // namespace mixstress
