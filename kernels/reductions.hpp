#pragma once
// Deterministic parallel reductions: the particle range is cut into blocks of
// a fixed size (independent of the thread count), each block is summed in
// order, then the block sums are added in order.
#include <cstdint>

#include "parallel.hpp"
#include <vector>

namespace mixstress {

inline constexpr std::int64_t kReductionBlock = 512;

inline std::int64_t block_count(std::int64_t n) { return (n + kReductionBlock - 1) / kReductionBlock; }

// term(i) -> Acc; Acc needs += and value-initialisation to zero.
template <class Acc, class Term>
Acc deterministic_sum(std::int64_t n, std::vector<Acc>& scratch, Term term) {
  const std::int64_t blocks = block_count(n);
  scratch.assign(blocks, Acc{});
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t b = 0; b < blocks; ++b) {
    Acc s{};
    const std::int64_t end = std::min(n, (b + 1) * kReductionBlock);
    for (std::int64_t i = b * kReductionBlock; i < end; ++i) s += term(i);
    scratch[b] = s;
  }
  Acc total{};
  for (std::int64_t b = 0; b < blocks; ++b) total += scratch[b];
  return total;
}

}  // namespace mixstress
