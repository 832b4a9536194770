#pragma once
// Stress tensors: rotation to a cylindrical basis and the deviatoric measures
// of ../shared/spec/hare-bed.md section 4. Row-major m[3 i + j] = sigma_ij.
#include <cmath>

#include "vec3.hpp"

namespace mixstress {

// sigma in the basis (e_r, e_theta, e_z) at the angle whose cosine and sine
// are given: Q sigma Q^T with the rows of Q the basis vectors.
template <class T>
Mat3<T> to_cylindrical(const Mat3<T>& s, T c, T sn) {
  const T q[9] = {c, sn, 0, -sn, c, 0, 0, 0, 1};
  Mat3<T> out{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      T v = 0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) v += q[3 * i + a] * s.m[3 * a + b] * q[3 * j + b];
      out.m[3 * i + j] = v;
    }
  return out;
}

// The published deviatoric stress, from the diagonal only.
template <class T>
T tau_deviatoric_diagonal(const Mat3<T>& s) {
  const T a = s.m[0] - s.m[4], b = s.m[0] - s.m[8], c = s.m[4] - s.m[8];
  return std::sqrt((a * a + b * b + c * c) / 6);
}

// sqrt(J2) of the symmetric part (a single particle's f (x) l sum is not
// exactly symmetric; its antisymmetric part is the unbalanced torque).
// Equals tau_deviatoric_diagonal when the off-diagonal entries vanish.
template <class T>
T sqrt_j2(const Mat3<T>& s) {
  const T a = s.m[0] - s.m[4], b = s.m[0] - s.m[8], c = s.m[4] - s.m[8];
  const T xy = (s.m[1] + s.m[3]) / 2, xz = (s.m[2] + s.m[6]) / 2, yz = (s.m[5] + s.m[7]) / 2;
  return std::sqrt((a * a + b * b + c * c) / 6 + xy * xy + xz * xz + yz * yz);
}

}  // namespace mixstress
