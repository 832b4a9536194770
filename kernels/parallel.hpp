#pragma once
// Below this many particles a kernel runs on the calling thread: forking a
// team costs more than the loop. Results do not depend on it (every kernel's
// result is independent of the thread count).
#include <cstdint>

namespace mixstress {
inline constexpr std::int64_t kParallelMinParticles = 1024;

// Particles per block of the force passes (the pair pass lists a block's
// touching pairs into the lanes at a time).
inline constexpr std::int64_t kPairBlock = 64;
inline std::int64_t pair_block_count(std::int64_t n) { return (n + kPairBlock - 1) / kPairBlock; }
}  // namespace mixstress
