#pragma once
// The neighbour list's build (kernels/neighbor_list.hpp) on OpenMP threads:
// each loop over the particles' rows split evenly (schedule(static)), on the
// calling thread below kParallelMinParticles. The rows are independent, so
// the list does not depend on the split.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "../../kernels/cell_list.hpp"
#include "../../kernels/neighbor_list.hpp"
#include "../../kernels/parallel.hpp"

namespace mixstress {

template <class T>
void build_neighbor_list(NeighborList& nl, const CellGrid<T>& grid, const CellSort& cells, const std::vector<Vec3<T>>& position,
                         const std::vector<T>& radius, const std::vector<std::int32_t>& id, T skin, ImageCells images = {}) {
  const std::int64_t n = static_cast<std::int64_t>(position.size());
  nl.start_build(n);
  for (;;) {
    nl.fit_rows(n);
    int need = 0;
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles) reduction(max : need)
    for (std::int64_t i = 0; i < n; ++i) need = std::max(need, nl.list_row(grid, cells, position, radius, id, skin, i, images));
    if (!nl.widen(need)) break;
  }
  nl.start_compress(n);
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t i = 0; i < n; ++i) nl.compress_row(i);
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t i = 0; i < n; ++i) nl.reverse_row(i);
}

}  // namespace mixstress
