#pragma once
// Verlet neighbour list built from the sorted cell list.
//
// With images (a periodic half vessel, host/half_turn.hpp): the store's
// first `owned` slots are the particles, the rest images of some of them
// (in cell order of their own, `ImageCells`). A particle owns every pair
// with an image (so both particles of a pair across the seam compute it,
// each its own force; the images' shares are not read), images own none,
// and image-image pairs are not listed.
//
// Each pair is owned by its member with the smaller persistent id: the owner
// computes the contact once and keeps the contact history. The owner's row
// `upper` lists the partners with a larger id; the row `lower` lists, for every
// particle, the slots in its partners' `upper` rows where it appears (and
// `lower_slot` the way back), so the gather pass can add the partner's share
// without atomics and in a fixed order. Rows have a fixed width that grows
// (and the build repeats) only when a particle has more candidates than fit.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "parallel.hpp"
#include "cell_list.hpp"
#include "vec3.hpp"

namespace mixstress {

// The images' cell list (their slots from `owned` on): none by default.
struct ImageCells {
  const CellSort* cells = nullptr;
  std::int64_t owned = 0;
};

struct NeighborList {
  // Compressed rows (CSR): the upper row of particle i is
  // upper[upper_offset[i] .. upper_offset[i+1]); an entry's index e is also
  // its slot in the per-pair buffers. lower[lower_offset[i] ..) holds those
  // pair indices e where i is the partner.
  std::vector<std::int32_t> upper_offset, upper;
  std::vector<std::int32_t> owner;  // per entry: the particle whose row holds it
  std::vector<std::int32_t> lower_offset, lower;
  // Per entry e: its position in `lower` (lower[lower_slot[e]] == e). The
  // pair pass writes the partner's share there, so the gather reads each
  // particle's incoming shares from one contiguous run.
  std::vector<std::int32_t> lower_slot;
  std::vector<std::int32_t> lower_owner;  // per lower slot: the particle whose row holds it
  // Fixed-width scratch rows for the build; the width grows only when a
  // particle has more candidates than fit.
  int width = 32;
  std::vector<std::int32_t> row_upper, row_lower;
  std::vector<std::int32_t> count_upper, count_lower;
  std::int64_t builds = 0;

  std::int64_t pair_count() const { return upper_offset.empty() ? 0 : upper_offset.back(); }

  // Room for `entries` pairs, so that a build with a few more does not
  // reallocate (and fault fresh pages in) during a run.
  void reserve(std::size_t entries) {
    for (auto* v : {&upper, &owner, &lower, &lower_slot, &lower_owner}) v->reserve(entries);
  }

  // Particle i's candidates from the 27 cells around it (and, with images,
  // the images in them), into its upper row ru and lower row rl (W places
  // each); nu, nl: how many counted.
  template <class T>
  static MIXSTRESS_INLINE void list_candidates(const CellGrid<T>& grid, const CellSort& cells, const std::vector<Vec3<T>>& position,
                                               const std::vector<T>& radius, const std::vector<std::int32_t>& id, T skin, std::int64_t i,
                                               int W, std::int32_t* ru, std::int32_t* rl, int& nu, int& nl, ImageCells images = {}) {
    const Vec3<T> pi = position[i];
    const T ri = radius[i];
    const std::int32_t idi = id[i];
    // Branch-free: whether a candidate is within reach, and whether it is
    // an upper or a lower partner, are coin tosses (two mispredictions per
    // candidate made the build ~900 cycles per particle). Every candidate
    // is written to the next place of both rows and advances one of them
    // only if it counts; a row that overflows keeps writing its last place
    // and the build repeats wider.
    const auto scan = [&](std::int32_t b, std::int32_t e) {
      for (std::int32_t j = b; j < e; ++j) {
        const T reach = ri + radius[j] + skin;
        const bool in = (norm2(position[j] - pi) < reach * reach) & (j != i);
        const bool is_upper = id[j] > idi;
        ru[std::min(nu, W - 1)] = j;
        rl[std::min(nl, W - 1)] = j;
        nu += in & is_upper;
        nl += in & !is_upper;
      }
    };
    const bool i_image = images.cells && i >= images.owned;
    const auto scan_images = [&](std::int32_t b, std::int32_t e) {
      if (i_image) return;  // image-image pairs are not listed
      for (std::int32_t j = b; j < e; ++j) {
        const T reach = ri + radius[j] + skin;
        ru[std::min(nu, W - 1)] = j;
        nu += norm2(position[j] - pi) < reach * reach;
      }
    };
    int ix, iy, iz;
    grid.coords(pi, ix, iy, iz);
    for (int dx = -1; dx <= 1; ++dx) {
      const int cx = ix + dx;
      if (cx < 0 || cx >= grid.nx) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int cy = iy + dy;
        if (cy < 0 || cy >= grid.ny) continue;
        // The three cells along z are consecutive keys: one slot range.
        const int cz0 = std::max(iz - 1, 0), cz1 = std::min(iz + 1, grid.nz - 1);
        const std::int32_t k0 = grid.key(cx, cy, cz0), k1 = grid.key(cx, cy, cz1) + 1;
        if (!i_image) scan(cells.cell_start[k0], cells.cell_start[k1]);
        else scan_lower_of_image(position, radius, skin, pi, ri, cells.cell_start[k0], cells.cell_start[k1], W, rl, nl);
        if (images.cells) {
          const std::int32_t off = static_cast<std::int32_t>(images.owned);
          scan_images(off + images.cells->cell_start[k0], off + images.cells->cell_start[k1]);
        }
      }
    }
  }

  // An image's lower row: every particle within reach (each owns its pair
  // with the image).
  template <class T>
  static MIXSTRESS_INLINE void scan_lower_of_image(const std::vector<Vec3<T>>& position, const std::vector<T>& radius, T skin, Vec3<T> pi,
                                                   T ri, std::int32_t b, std::int32_t e, int W, std::int32_t* rl, int& nl) {
    for (std::int32_t j = b; j < e; ++j) {
      const T reach = radius[j] + ri + skin;
      rl[std::min(nl, W - 1)] = j;
      nl += norm2(pi - position[j]) < reach * reach;
    }
  }

  // A build, in parts that a driver runs (host/openmp/neighbor_build.hpp):
  // start_build; then fit_rows, list_row for every particle (rows are
  // independent) and widen, repeated while widen says the rows were too
  // narrow; then start_compress, compress_row for every particle, and
  // reverse_row for every particle (each loop's rows are independent).
  void start_build(std::int64_t n) {
    ++builds;
    count_upper.resize(n);
    count_lower.resize(n);
  }
  void fit_rows(std::int64_t n) {
    row_upper.resize(std::size_t(n) * width);
    row_lower.resize(std::size_t(n) * width);
  }

  // Particle i's candidates (centre distance < r_i + r_j + skin) into its
  // rows; returns the width the row needs. `position` etc. must be in the
  // order of `cells` (freshly sorted).
  template <class T>
  MIXSTRESS_INLINE int list_row(const CellGrid<T>& grid, const CellSort& cells, const std::vector<Vec3<T>>& position,
                                const std::vector<T>& radius, const std::vector<std::int32_t>& id, T skin, std::int64_t i,
                                ImageCells images = {}) {
    const int W = width;
    int nu = 0, nl = 0;
    list_candidates(grid, cells, position, radius, id, skin, i, W, row_upper.data() + std::size_t(i) * W,
                    row_lower.data() + std::size_t(i) * W, nu, nl, images);
    count_upper[i] = nu;
    count_lower[i] = nl;
    return std::max(nu, nl);
  }

  // After the rows were listed: whether they must be listed again, wider
  // (`need`: the widest row's need). A row holds width - 1 entries: its
  // last place is where the candidates after a full row keep writing
  // (list_candidates), so a row of exactly `width` entries has lost its
  // last one to them and is listed again too.
  bool widen(int need) {
    if (need < width) return false;
    width = need + 8;
    return true;
  }

  // The rows into flat arrays (exclusive scans, then copies by row) and the
  // reverse index.
  void start_compress(std::int64_t n) {
    upper_offset.resize(n + 1);
    lower_offset.resize(n + 1);
    upper_offset[0] = lower_offset[0] = 0;
    for (std::int64_t i = 0; i < n; ++i) {
      upper_offset[i + 1] = upper_offset[i] + count_upper[i];
      lower_offset[i + 1] = lower_offset[i] + count_lower[i];
    }
    upper.resize(upper_offset[n]);
    owner.resize(upper_offset[n]);
    lower.resize(lower_offset[n]);
    lower_slot.resize(upper_offset[n]);
    lower_owner.resize(lower_offset[n]);
  }
  MIXSTRESS_INLINE void compress_row(std::int64_t i) {
    const int W = width;
    for (int k = 0; k < count_upper[i]; ++k) {
      upper[upper_offset[i] + k] = row_upper[std::size_t(i) * W + k];
      owner[upper_offset[i] + k] = static_cast<std::int32_t>(i);
    }
  }
  // Where i stands in each lower partner's upper row (after every
  // compress_row).
  MIXSTRESS_INLINE void reverse_row(std::int64_t i) {
    const int W = width;
    for (int k = 0; k < count_lower[i]; ++k) {
      const std::int32_t j = row_lower[std::size_t(i) * W + k];
      std::int32_t e = upper_offset[j];
      while (upper[e] != i) ++e;  // present by symmetry of the cutoff
      lower[lower_offset[i] + k] = e;
      lower_slot[e] = lower_offset[i] + k;
      lower_owner[lower_offset[i] + k] = static_cast<std::int32_t>(i);
    }
  }
};

}  // namespace mixstress
