#pragma once
// Cell list, GPU style: a key per particle, a stable counting sort in
// chunks (count per chunk, exclusive scan, fill), and cell start offsets.
// The sort result is unique (stable by key), so it does not depend on the
// number of threads or chunks.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "vec3.hpp"

namespace mixstress {

// The order of CellGrid::key, stored with saved states (their particles are
// in this order; a state sorted another way cannot resume exactly).
inline constexpr const char* kCellKeyOrder = "x-y-z";

template <class T>
struct CellGrid {
  Vec3<T> lo{0, 0, 0};  // m, lower corner of the domain
  Vec3<T> hi{0, 0, 0};  // m, upper corner
  int nx = 1, ny = 1, nz = 1;

  static CellGrid make(Vec3<T> lo, Vec3<T> hi, T min_cell_size) {
    CellGrid g;
    g.lo = lo;
    g.hi = hi;
    auto count = [&](T extent) { return std::max(1, static_cast<int>(std::floor(extent / min_cell_size))); };
    g.nx = count(hi.x - lo.x);
    g.ny = count(hi.y - lo.y);
    g.nz = count(hi.z - lo.z);
    // Each axis gets the most cells that are still at least min_cell_size wide.
    return g;
  }
  std::int64_t cell_count() const { return std::int64_t(nx) * ny * nz; }
  T inv_dx() const { return T(nx) / (hi.x - lo.x); }
  T inv_dy() const { return T(ny) / (hi.y - lo.y); }
  T inv_dz() const { return T(nz) / (hi.z - lo.z); }

  // Cell coordinates, clamped so that a particle exactly on the upper face
  // lands in the last cell.
  void coords(Vec3<T> p, int& ix, int& iy, int& iz) const {
    ix = std::clamp(static_cast<int>((p.x - lo.x) * inv_dx()), 0, nx - 1);
    iy = std::clamp(static_cast<int>((p.y - lo.y) * inv_dy()), 0, ny - 1);
    iz = std::clamp(static_cast<int>((p.z - lo.z) * inv_dz()), 0, nz - 1);
  }
  // x slowest, z fastest. The threads split the sorted particles into
  // contiguous ranges, so the boundary between two threads is a plane
  // normal to the slowest axis, and the particles within a cell of it (the
  // halo) read partners the other core wrote: 1.2-1.7x slower per block
  // (docs/performance.md). The beds here are wider than tall (94 mm across,
  // 46-60 mm high), so a vertical plane through the axis (D x H) cuts
  // fewer cells than a horizontal one (pi D^2 / 4): z slowest was 5 %
  // slower on two threads. z fastest also keeps the three cells along an
  // axis that the neighbour build reads as one slot range the shortest
  // (the bed's height).
  std::int32_t key(int ix, int iy, int iz) const { return (ix * ny + iy) * nz + iz; }
};

// Output of the sort: order[k] = old index of the particle now in slot k;
// cell_start[c] .. cell_start[c+1] are the slots of cell c. The sort is in
// three parts, run by a driver (host/openmp/cell_sort.hpp): start, then
// count_chunk for every chunk, scan, then fill_chunk for every chunk. A
// chunk is a contiguous range of particles; chunks are independent within
// each part.
struct CellSort {
  std::vector<std::int32_t> key;          // per particle (old order)
  std::vector<std::int32_t> order;        // new slot -> old index
  std::vector<std::int32_t> cell_start;   // cell_count + 1
  std::vector<std::int32_t> chunk_count;  // chunks x cells, scratch
  int chunks = 1;

  // Room for n particles in `chunks` chunks (at least 1).
  void start(std::int64_t n, std::int64_t cells, int chunks_wanted) {
    key.resize(n);
    order.resize(n);
    cell_start.assign(cells + 1, 0);
    chunks = std::max(1, chunks_wanted);
    chunk_count.assign(std::size_t(chunks) * cells, 0);
  }
  std::int64_t particles() const { return static_cast<std::int64_t>(key.size()); }
  std::int64_t cells() const { return static_cast<std::int64_t>(cell_start.size()) - 1; }
  std::int64_t chunk_begin(int c) const { return particles() * c / chunks; }

  // The keys of chunk c's particles, and how many of them each cell holds.
  template <class T>
  void count_chunk(const CellGrid<T>& grid, const std::vector<Vec3<T>>& position, int c) {
    std::int32_t* cnt = chunk_count.data() + std::size_t(c) * cells();
    const std::int64_t i1 = chunk_begin(c + 1);
    for (std::int64_t i = chunk_begin(c); i < i1; ++i) {
      int ix, iy, iz;
      grid.coords(position[i], ix, iy, iz);
      key[i] = grid.key(ix, iy, iz);
      ++cnt[key[i]];
    }
  }

  // Exclusive scan, cell-major then chunk: chunk_count becomes the first
  // slot of (chunk, cell), which keeps the sort stable.
  void scan() {
    const std::int64_t n_cells = cells();
    std::int32_t running = 0;
    for (std::int64_t cell = 0; cell < n_cells; ++cell) {
      cell_start[cell] = running;
      for (int c = 0; c < chunks; ++c) {
        std::int32_t& v = chunk_count[std::size_t(c) * n_cells + cell];
        const std::int32_t here = v;
        v = running;
        running += here;
      }
    }
    cell_start[n_cells] = running;
  }

  // Chunk c's particles into their slots.
  void fill_chunk(int c) {
    std::int32_t* next = chunk_count.data() + std::size_t(c) * cells();
    const std::int64_t i1 = chunk_begin(c + 1);
    for (std::int64_t i = chunk_begin(c); i < i1; ++i) order[next[key[i]]++] = static_cast<std::int32_t>(i);
  }
};

}  // namespace mixstress
