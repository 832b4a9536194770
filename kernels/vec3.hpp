#pragma once
// Small 3-vector used inside pointwise kernels. Plain aggregate: trivially
// copyable, so arrays of it are flat memory a GPU port can copy as is.
#include <cmath>
#include <cstdint>

// Pointwise kernels are small and called from hot loops; GCC's inlining
// heuristics give up on some of them (measured: ~2x in the wall loop).
#define MIXSTRESS_INLINE inline __attribute__((always_inline))

namespace mixstress {

template <class T>
struct Vec3 {
  T x, y, z;
};

template <class T>
MIXSTRESS_INLINE Vec3<T> operator+(Vec3<T> a, Vec3<T> b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
MIXSTRESS_INLINE Vec3<T> operator-(Vec3<T> a, Vec3<T> b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
MIXSTRESS_INLINE Vec3<T> operator-(Vec3<T> a) {
  return {-a.x, -a.y, -a.z};
}
template <class T>
MIXSTRESS_INLINE Vec3<T> operator*(T s, Vec3<T> a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
MIXSTRESS_INLINE Vec3<T> operator*(Vec3<T> a, T s) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
MIXSTRESS_INLINE Vec3<T>& operator+=(Vec3<T>& a, Vec3<T> b) {
  a.x += b.x;
  a.y += b.y;
  a.z += b.z;
  return a;
}
template <class T>
MIXSTRESS_INLINE Vec3<T>& operator-=(Vec3<T>& a, Vec3<T> b) {
  a.x -= b.x;
  a.y -= b.y;
  a.z -= b.z;
  return a;
}
template <class T>
MIXSTRESS_INLINE bool operator==(Vec3<T> a, Vec3<T> b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}

template <class T>
MIXSTRESS_INLINE T dot(Vec3<T> a, Vec3<T> b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
MIXSTRESS_INLINE Vec3<T> cross(Vec3<T> a, Vec3<T> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T>
MIXSTRESS_INLINE T norm2(Vec3<T> a) {
  return dot(a, a);
}
template <class T>
MIXSTRESS_INLINE T norm(Vec3<T> a) {
  return std::sqrt(dot(a, a));
}
// a if c, else b, as three scalar selects. Branches that merge whole Vec3
// values leave Clang with two-float vector phis (the ABI's coercion of a
// returned Vec3<float>) that its loop vectoriser refuses: the float contact
// law ran scalar, 2.7x slower.
template <class T>
MIXSTRESS_INLINE Vec3<T> select(bool c, Vec3<T> a, Vec3<T> b) {
  return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
}
template <class T>
MIXSTRESS_INLINE bool is_finite(Vec3<T> a) {
  return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}
// Element i of a Vec3 array read and written component by component. In an
// `omp simd` loop GCC does not vectorise a whole-struct copy ("more than one
// data ref"): the plain `a[i]` made kick_drift scalar (docs/performance.md).
template <class T>
MIXSTRESS_INLINE Vec3<T> load_vec(const Vec3<T>* __restrict a, std::int64_t i) {
  return {a[i].x, a[i].y, a[i].z};
}
template <class T>
MIXSTRESS_INLINE void store_vec(Vec3<T>* __restrict a, std::int64_t i, Vec3<T> v) {
  a[i].x = v.x;
  a[i].y = v.y;
  a[i].z = v.z;
}
template <class U, class T>
inline Vec3<U> cast(Vec3<T> a) {
  return {static_cast<U>(a.x), static_cast<U>(a.y), static_cast<U>(a.z)};
}

// 3x3 tensor, row-major: m[3 a + b].
template <class T>
struct Mat3 {
  T m[9];
};
template <class T>
inline Mat3<T>& add_outer(Mat3<T>& t, Vec3<T> a, Vec3<T> b) {  // t += a (x) b
  const T av[3] = {a.x, a.y, a.z}, bv[3] = {b.x, b.y, b.z};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t.m[3 * i + j] += av[i] * bv[j];
  return t;
}

// Rotation about the z axis by the angle whose cosine and sine are given.
template <class T>
MIXSTRESS_INLINE Vec3<T> rotate_z(Vec3<T> a, T c, T s) {
  return {c * a.x - s * a.y, s * a.x + c * a.y, a.z};
}

}  // namespace mixstress
