#pragma once
// A deterministic sum over the particles (kernels/reductions.hpp): the
// blocks, of a size independent of the thread count, summed on the threads,
// then added in order.
#include <cstdint>
#include <vector>

#include "../../kernels/parallel.hpp"
#include "../../kernels/reductions.hpp"

namespace mixstress {

template <class Acc, class Term>
Acc deterministic_sum(std::int64_t n, std::vector<Acc>& scratch, Term term) {
  const std::int64_t blocks = block_count(n);
  scratch.assign(blocks, Acc{});
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t b = 0; b < blocks; ++b) scratch[b] = block_sum<Acc>(n, b, term);
  return add_block_sums(scratch.data(), blocks);
}

}  // namespace mixstress
