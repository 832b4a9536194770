#pragma once
// Verlet neighbour list built from the sorted cell list.
//
// Each pair is owned by its member with the smaller persistent id: the owner
// computes the contact once and keeps the contact history. The owner's row
// `upper` lists the partners with a larger id; the row `lower` lists, for every
// particle, the slots in its partners' `upper` rows where it appears, so the
// gather pass can add the partner's share without atomics and in a fixed
// order. Rows have a fixed width that grows (and the build repeats) only when
// a particle has more candidates than fit.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "cell_list.hpp"
#include "vec3.hpp"

namespace mixstress {

struct NeighborList {
  int width_upper = 16, width_lower = 16;
  std::vector<std::int32_t> upper;        // n x width_upper, partner slot index
  std::vector<std::int32_t> upper_count;  // n
  std::vector<std::int32_t> lower;        // n x width_lower: index into `upper` (row * width + k)
  std::vector<std::int32_t> lower_count;  // n
  std::vector<std::int32_t> lower_partner;// scratch: partner slot, n x width_lower
  std::int64_t builds = 0;

  std::int64_t pair_count() const {
    std::int64_t s = 0;
    for (auto c : upper_count) s += c;
    return s;
  }

  // Candidates: centre distance < r_i + r_j + skin. `position` etc. must be in
  // the order of `cells` (freshly sorted).
  template <class T>
  void build(const CellGrid<T>& grid, const CellSort& cells, const std::vector<Vec3<T>>& position,
             const std::vector<T>& radius, const std::vector<std::int32_t>& id, T skin) {
    const std::int64_t n = static_cast<std::int64_t>(position.size());
    ++builds;
    for (;;) {
      upper.resize(std::size_t(n) * width_upper);
      lower_partner.resize(std::size_t(n) * width_lower);
      upper_count.assign(n, 0);
      lower_count.assign(n, 0);
      int need_upper = 0, need_lower = 0;
#pragma omp parallel for schedule(static) reduction(max : need_upper, need_lower)
      for (std::int64_t i = 0; i < n; ++i) {
        const Vec3<T> pi = position[i];
        const T ri = radius[i];
        const std::int32_t idi = id[i];
        int ix, iy, iz;
        grid.coords(pi, ix, iy, iz);
        int nu = 0, nl = 0;
        std::int32_t* row_u = upper.data() + std::size_t(i) * width_upper;
        std::int32_t* row_l = lower_partner.data() + std::size_t(i) * width_lower;
        for (int dz = -1; dz <= 1; ++dz) {
          const int cz = iz + dz;
          if (cz < 0 || cz >= grid.nz) continue;
          for (int dy = -1; dy <= 1; ++dy) {
            const int cy = iy + dy;
            if (cy < 0 || cy >= grid.ny) continue;
            // The three cells along x are consecutive keys: one slot range.
            const int cx0 = std::max(ix - 1, 0), cx1 = std::min(ix + 1, grid.nx - 1);
            const std::int32_t b = cells.cell_start[grid.key(cx0, cy, cz)];
            const std::int32_t e = cells.cell_start[grid.key(cx1, cy, cz) + 1];
            for (std::int32_t j = b; j < e; ++j) {
              if (j == i) continue;
              const T reach = ri + radius[j] + skin;
              if (norm2(position[j] - pi) >= reach * reach) continue;
              if (id[j] > idi) {
                if (nu < width_upper) row_u[nu] = j;
                ++nu;
              } else {
                if (nl < width_lower) row_l[nl] = j;
                ++nl;
              }
            }
          }
        }
        upper_count[i] = std::min(nu, width_upper);
        lower_count[i] = std::min(nl, width_lower);
        need_upper = std::max(need_upper, nu);
        need_lower = std::max(need_lower, nl);
      }
      if (need_upper <= width_upper && need_lower <= width_lower) break;
      width_upper = std::max(width_upper, need_upper + 4);
      width_lower = std::max(width_lower, need_lower + 4);
    }
    // Reverse index: where does i stand in each lower partner's upper row?
    lower.resize(std::size_t(n) * width_lower);
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      for (int k = 0; k < lower_count[i]; ++k) {
        const std::int32_t j = lower_partner[std::size_t(i) * width_lower + k];
        const std::int32_t* row = upper.data() + std::size_t(j) * width_upper;
        int p = 0;
        while (row[p] != i) ++p;  // present by symmetry of the cutoff
        lower[std::size_t(i) * width_lower + k] = j * width_upper + p;
      }
    }
  }
};

// True when some particle moved more than half the skin since the last build
// (then a pair outside the list could have come into contact).
template <class T>
bool needs_rebuild(const std::vector<Vec3<T>>& position, const std::vector<Vec3<T>>& position_at_build, T skin) {
  const std::int64_t n = static_cast<std::int64_t>(position.size());
  const T limit2 = T(0.25) * skin * skin;
  bool any = false;
#pragma omp parallel for schedule(static) reduction(|| : any)
  for (std::int64_t i = 0; i < n; ++i) any = any || norm2(position[i] - position_at_build[i]) > limit2;
  return any;
}

}  // namespace mixstress
