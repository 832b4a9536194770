#pragma once
// A cheap per-thread clock for timing the phases inside a pass block by
// block: the x86 time-stamp counter (~25 cycles a read, against ~60 for
// omp_get_wtime), else steady_clock nanoseconds. Its ticks are converted to
// seconds against the wall clock over the same passes (ForcePassTimes).
#include <chrono>
#include <cstdint>
#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

namespace mixstress {

inline std::uint64_t clock_ticks() {
#if defined(__x86_64__) || defined(__i386__)
  return __rdtsc();
#else
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
#endif
}

// One thread's ticks in the finish pass's phases, summed over its blocks
// (own cache line: the threads add to theirs at every block).
struct alignas(64) FinishPhaseTicks {
  std::uint64_t gather = 0, walls = 0, end = 0;  // end: the closing kick (+ the next kick and drift)
};

}  // namespace mixstress
