#pragma once
// Eight scattered Vec3<double> moved to and from structure-of-arrays lanes
// (AVX-512): each Vec3 read as one 4-wide load, the eight transposed into x,
// y, z registers by eleven permutations (and back by six), instead of 24
// scalar loads and 24 scalar stores. Used by the pair pass's lane copy and
// its shares (pair_lanes.hpp).
#include <cstdint>

#include "simd.hpp"
#include "vec3.hpp"

#ifdef MIXSTRESS_AVX512
// GCC 12 warns about the deliberately undefined upper half in its own
// 256-to-512 cast intrinsic (a false positive, as in integrate.hpp).
#pragma GCC diagnostic push
#ifndef __clang__
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#pragma GCC diagnostic ignored "-Wuninitialized"
namespace mixstress {

struct Vec3x8 {
  __m512d x, y, z;
};

// a.x a.y a.z 0 (a masked load: never reads past the Vec3).
MIXSTRESS_INLINE __m256d load_xyz(const Vec3<double>* a) { return _mm256_maskz_loadu_pd(0x7, &a->x); }

// Lane c of the four results is element 0..3 of wxyz(c) (a __m256d), c =
// 0..7 (quaternions, four scalars side by side).
template <class Wxyz>
MIXSTRESS_INLINE void transpose4_to_lanes(Wxyz&& wxyz, __m512d out[4]) {
  const __m512d p01 = _mm512_insertf64x4(_mm512_castpd256_pd512(wxyz(0)), wxyz(1), 1);
  const __m512d p23 = _mm512_insertf64x4(_mm512_castpd256_pd512(wxyz(2)), wxyz(3), 1);
  const __m512d p45 = _mm512_insertf64x4(_mm512_castpd256_pd512(wxyz(4)), wxyz(5), 1);
  const __m512d p67 = _mm512_insertf64x4(_mm512_castpd256_pd512(wxyz(6)), wxyz(7), 1);
  const __m512i e01 = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13), e23 = _mm512_setr_epi64(2, 6, 10, 14, 3, 7, 11, 15);
  const __m512d a03 = _mm512_permutex2var_pd(p01, e01, p23);  // w0..w3 x0..x3
  const __m512d b03 = _mm512_permutex2var_pd(p01, e23, p23);  // y0..y3 z0..z3
  const __m512d a47 = _mm512_permutex2var_pd(p45, e01, p67);
  const __m512d b47 = _mm512_permutex2var_pd(p45, e23, p67);
  out[0] = _mm512_shuffle_f64x2(a03, a47, 0x44);
  out[1] = _mm512_shuffle_f64x2(a03, a47, 0xEE);
  out[2] = _mm512_shuffle_f64x2(b03, b47, 0x44);
  out[3] = _mm512_shuffle_f64x2(b03, b47, 0xEE);
}

// Lane c of the result is xyz(c) (a __m256d holding x y z in its first three
// elements), c = 0..7: the first three of the four (the compiler drops the
// fourth's shuffle).
template <class Xyz>
MIXSTRESS_INLINE Vec3x8 transpose_to_lanes(Xyz&& xyz) {
  __m512d out[4];
  transpose4_to_lanes(xyz, out);
  return {out[0], out[1], out[2]};
}

// The inverse: put(c, reg, mask) stores contact c's x y z, which are the
// elements of `reg` selected by `mask` (0x07 or 0x70), e.g. with
// _mm512_mask_storeu_pd(dst - 4 * (mask == 0x70), mask, reg).
template <class Put>
MIXSTRESS_INLINE void transpose_from_lanes(const Vec3x8& v, Put&& put) {
  const __m512d xy03 = _mm512_shuffle_f64x2(v.x, v.y, 0x44);  // x0..x3 y0..y3
  const __m512d xy47 = _mm512_shuffle_f64x2(v.x, v.y, 0xEE);  // x4..x7 y4..y7
  const __m512d p01 = _mm512_permutex2var_pd(xy03, _mm512_setr_epi64(0, 4, 8, 8, 1, 5, 9, 9), v.z);
  const __m512d p23 = _mm512_permutex2var_pd(xy03, _mm512_setr_epi64(2, 6, 10, 10, 3, 7, 11, 11), v.z);
  const __m512d p45 = _mm512_permutex2var_pd(xy47, _mm512_setr_epi64(0, 4, 12, 12, 1, 5, 13, 13), v.z);
  const __m512d p67 = _mm512_permutex2var_pd(xy47, _mm512_setr_epi64(2, 6, 14, 14, 3, 7, 15, 15), v.z);
  put(0, p01, __mmask8(0x07));
  put(1, p01, __mmask8(0x70));
  put(2, p23, __mmask8(0x07));
  put(3, p23, __mmask8(0x70));
  put(4, p45, __mmask8(0x07));
  put(5, p45, __mmask8(0x70));
  put(6, p67, __mmask8(0x07));
  put(7, p67, __mmask8(0x70));
}

// Stores the x y z selected by `mask` (as passed to a put above) at a.
MIXSTRESS_INLINE void store_xyz(Vec3<double>* a, __m512d reg, __mmask8 mask) {
  // For 0x70 the register's element 4 is a->x (the address is only formed;
  // the masked-off elements are not touched).
  const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(&a->x) - (mask == 0x70 ? 4 * sizeof(double) : 0);
  _mm512_mask_storeu_pd(reinterpret_cast<void*>(at), mask, reg);
}

}  // namespace mixstress
#pragma GCC diagnostic pop
#endif
