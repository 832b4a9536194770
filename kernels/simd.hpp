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
inline std::int64_t whole_vectors(std::int64_t count) { return (count + kLaneWidth<T> - 1) & ~(kLaneWidth<T> - 1); }
}  // namespace mixstress
