#pragma once
// The cell sort (kernels/cell_list.hpp) on OpenMP threads: one chunk of
// particles per thread in the count and fill parts, the scan on the calling
// thread. The result does not depend on the chunk count (the sort is stable
// by key).
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "../../kernels/cell_list.hpp"

namespace mixstress {

template <class T>
void sort_cells(CellSort& sort, const CellGrid<T>& grid, const std::vector<Vec3<T>>& position) {
  sort.start(static_cast<std::int64_t>(position.size()), grid.cell_count(), std::max(1, omp_get_max_threads()));
  const int chunks = sort.chunks;
#pragma omp parallel for schedule(static, 1)
  for (int c = 0; c < chunks; ++c) sort.count_chunk(grid, position, c);
  sort.scan();
#pragma omp parallel for schedule(static, 1)
  for (int c = 0; c < chunks; ++c) sort.fill_chunk(c);
}

}  // namespace mixstress
