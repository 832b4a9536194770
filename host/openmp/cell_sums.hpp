#pragma once
// The measurement cells' sums of one instant (kernels/measurement_cells.hpp)
// on OpenMP threads: the particle blocks split evenly (schedule(static)), on
// the calling thread below kParallelMinParticles, then the blocks' sums
// added in order, so the result does not depend on the thread count.
#include <cstdint>
#include <span>
#include <vector>

#include "../../kernels/measurement_cells.hpp"
#include "../../kernels/parallel.hpp"
#include "../../kernels/reductions.hpp"

namespace mixstress {

// Per-cell sums for every system (cells of system s start at offset[s]) of one
// instant. scratch holds one block's worth of cells per particle block.
template <class T>
void sum_cells(std::span<const SectorCells> systems, std::span<const int> offset, const CellInputs<T>& in, std::vector<CellSums>& scratch,
               std::span<CellSums> out) {
  const std::size_t cells = out.size();
  const std::int64_t n = in.n, blocks = block_count(n);
  scratch.assign(std::size_t(blocks) * cells, CellSums{});
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t b = 0; b < blocks; ++b) sum_cell_block(systems, offset, in, b, scratch.data() + std::size_t(b) * cells);
  add_cell_blocks(scratch, blocks, out);
}

}  // namespace mixstress
