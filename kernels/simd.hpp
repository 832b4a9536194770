#pragma once
// The one switch for the hand-vectorised kernel paths: AVX-512 (F, BW, VL)
// in the build's target, unless MIXSTRESS_PORTABLE_KERNELS is defined. Each
// such path stands in for a portable loop with the same result
// (test_integrate, test_neighbors, test_determinism).
#include <cstdint>

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__) && !defined(MIXSTRESS_PORTABLE_KERNELS)
#include <immintrin.h>
#define MIXSTRESS_AVX512 1
#endif

namespace mixstress {
// Contacts per vector of the lane loops (one 64-byte register). The law is
// evaluated in whole vectors, so lane storage holds this many more than
// the contacts listed; the compiler then needs no scalar remainder loop.
template <class T>
inline constexpr std::int64_t kLaneWidth = 64 / sizeof(T);
// `count` rounded up to whole vectors; the mask (not a division) tells the
// vectoriser the trip count is a multiple of the width, so it emits no
// remainder loop.
template <class T>
inline std::int64_t whole_vectors(std::int64_t count) {
  return (count + kLaneWidth<T> - 1) & ~(kLaneWidth<T> - 1);
}

// The indices k in [first, last) with flag[k] != 0, in order, into `out`
// (room for last - first + 16); returns how many. Whether a flag is set is
// close to a coin toss, so: a compress instruction per 16 flags (AVX-512),
// or every index written and only a set one advancing the count.
inline std::int64_t list_set_flags(const std::uint8_t* __restrict flag, std::int32_t first, std::int32_t last,
                                   std::int32_t* __restrict out) {
  std::int64_t count = 0;
#ifdef MIXSTRESS_AVX512
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (std::int32_t k = first; k < last; k += 16) {
    const std::int32_t m = last - k < 16 ? last - k : 16;
    const __m128i f = _mm_maskz_loadu_epi8(static_cast<__mmask16>((1u << m) - 1u), flag + k);
    const __mmask16 set = _mm_test_epi8_mask(f, f);
    _mm512_storeu_si512(out + count, _mm512_maskz_compress_epi32(set, _mm512_add_epi32(_mm512_set1_epi32(k), iota)));
    count += __builtin_popcount(static_cast<unsigned>(set));
  }
#else
  for (std::int32_t k = first; k < last; ++k) {
    out[count] = k;
    count += flag[k] != 0;
  }
#endif
  return count;
}
}  // namespace mixstress
