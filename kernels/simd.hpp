#pragma once
// The one switch for the hand-vectorised kernel paths: AVX-512 (F, BW, VL)
// in the build's target, unless MIXSTRESS_PORTABLE_KERNELS is defined. Each
// such path stands in for a portable loop with the same result
// (test_integrate, test_neighbors, test_determinism).
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__) && !defined(MIXSTRESS_PORTABLE_KERNELS)
#include <immintrin.h>
#define MIXSTRESS_AVX512 1
#endif
