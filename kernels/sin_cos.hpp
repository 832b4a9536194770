#pragma once
// sin and cos of one angle, written so that a loop over particles
// vectorises (a call to libm's sin or cos keeps the loop scalar): used by
// the rods' free-rotor drift (kernels/rigid_rotation.hpp), whose four trig
// calls per rod cost as much as the rest of the kick and drift.
// Cody-Waite reduction by pi/2 with fdlibm's three-part constant (exact
// products for |k| < 2^20, so |x| up to ~1.6e6 rad: a step turns a particle
// by far less, the time step bounding omega dt), Taylor polynomials on
// [-pi/4, pi/4] to degree 17 (sin) and 18 (cos), whose truncation is below
// 1e-20, and the quadrant by selects. Within 2 ulp of libm
// (tests/test_rigid_rotation.cpp).
#include <cmath>
#include <cstdint>

#include "vec3.hpp"

namespace mixstress {

template <class T>
struct SinCos {
  T sin, cos;
};

template <class T>
MIXSTRESS_INLINE SinCos<T> sin_cos(T x) {
  const T k = std::nearbyint(x * T(0.636619772367581343076));  // 2/pi
  const T r = ((x - k * T(1.57079632673412561417e+00)) - k * T(6.07710050630396597660e-11)) - k * T(2.02226624871116645580e-21);
  const T r2 = r * r;
  const T s =
      r + r * r2 *
              (T(-1.0 / 6) +
               r2 * (T(1.0 / 120) +
                     r2 * (T(-1.0 / 5040) +
                           r2 * (T(1.0 / 362880) + r2 * (T(-1.0 / 39916800) + r2 * (T(1.0 / 6227020800.0) +
                                                                                    r2 * (T(-1.0 / 1307674368000.0) +
                                                                                          r2 * (T(1.0 / 355687428096000.0) +
                                                                                                r2 * T(-1.0 / 121645100408832000.0)))))))));
  const T c =
      T(1) + r2 * (T(-0.5) +
                   r2 * (T(1.0 / 24) +
                         r2 * (T(-1.0 / 720) +
                               r2 * (T(1.0 / 40320) +
                                     r2 * (T(-1.0 / 3628800) +
                                           r2 * (T(1.0 / 479001600.0) +
                                                 r2 * (T(-1.0 / 87178291200.0) +
                                                       r2 * (T(1.0 / 20922789888000.0) + r2 * (T(-1.0 / 6402373705728000.0) +
                                                                                               r2 * T(1.0 / 2432902008176640000.0))))))))));
  // x = k pi/2 + r: quadrant k mod 4 (two's complement: -1 & 3 = 3).
  const std::int64_t quadrant = static_cast<std::int64_t>(k) & 3;
  const bool swap = (quadrant & 1) != 0;
  const T sin_r = swap ? c : s, cos_r = swap ? s : c;
  return {quadrant >= 2 ? -sin_r : sin_r, quadrant == 1 || quadrant == 2 ? -cos_r : cos_r};
}

}  // namespace mixstress
