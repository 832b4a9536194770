#pragma once
// Below this many particles a kernel runs on the calling thread: forking a
// team costs more than the loop. Results do not depend on it (every kernel's
// result is independent of the thread count).
#include <cstdint>

namespace mixstress {
inline constexpr std::int64_t kParallelMinParticles = 1024;
}
