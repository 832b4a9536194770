#pragma once
// Deterministic parallel reductions: the particle range is cut into blocks of
// a fixed size (independent of the thread count), each block is summed in
// order, then the block sums are added in order
// (host/openmp/deterministic_sum.hpp runs the blocks on the threads).
#include <algorithm>
#include <cstdint>

namespace mixstress {

inline constexpr std::int64_t kReductionBlock = 512;

inline std::int64_t block_count(std::int64_t n) { return (n + kReductionBlock - 1) / kReductionBlock; }

// The sum of term(i) over block b of [0, n), in order. term(i) -> Acc; Acc
// needs += and value-initialisation to zero.
template <class Acc, class Term>
Acc block_sum(std::int64_t n, std::int64_t b, Term& term) {
  Acc s{};
  const std::int64_t end = std::min(n, (b + 1) * kReductionBlock);
  for (std::int64_t i = b * kReductionBlock; i < end; ++i) s += term(i);
  return s;
}

// The block sums added in order.
template <class Acc>
Acc add_block_sums(const Acc* sums, std::int64_t blocks) {
  Acc total{};
  for (std::int64_t b = 0; b < blocks; ++b) total += sums[b];
  return total;
}

}  // namespace mixstress
