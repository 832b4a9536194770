#pragma once
// Contact history (the tangential spring of each touching pair).
//
// Between neighbour-list builds the history of pair entry e lives in the
// dense per-pair array `pair_tangential[e]`, next to the pair's other data,
// which is what the force loop touches every step. Across a rebuild it is
// kept per particle in fixed slots keyed by the partner's persistent id (GPU
// style: no maps, no pointers), which the sort permutes with the particles:
// stash (pair entries -> slots) before the sort, restore (slots -> the new
// list's entries) after the build. A zero displacement means "no history", so
// only non-zero entries take a slot, and a new contact starts from zero
// either way. More non-zero entries than slots is an error, not a loss.
#include <cstdint>
#include <vector>

#include "neighbor_list.hpp"
#include "parallel.hpp"
#include "vec3.hpp"

namespace mixstress {

template <class T>
struct ContactHistory {
  int slots = 16;                     // per particle; overflow is an error
  std::vector<std::int32_t> count;    // n
  std::vector<std::int32_t> partner;  // n x slots, persistent id of the partner
  std::vector<Vec3<T>> tangential;    // n x slots, m, tangential spring displacement

  void resize(std::size_t n) {
    count.resize(n, 0);
    partner.resize(n * slots, -1);
    tangential.resize(n * slots, Vec3<T>{0, 0, 0});
  }
};

// Pair entries -> per-particle slots. Returns the smallest slot index of a
// particle whose entries did not fit, or -1.
template <class T>
std::int64_t stash_history(const NeighborList& nl, const std::vector<Vec3<T>>& pair_tangential, const std::vector<std::int32_t>& id,
                           ContactHistory<T>& h) {
  const std::int64_t n = static_cast<std::int64_t>(h.count.size());
  const int S = h.slots;
  std::int64_t overflow = n;
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles) reduction(min : overflow)
  for (std::int64_t i = 0; i < n; ++i) {
    int c = 0;
    for (std::int32_t e = nl.upper_offset[i]; e < nl.upper_offset[i + 1]; ++e) {
      const Vec3<T> xi = pair_tangential[e];
      if (xi.x == T(0) && xi.y == T(0) && xi.z == T(0)) continue;
      if (c == S) {
        overflow = std::min(overflow, i);
        break;
      }
      h.partner[std::size_t(i) * S + c] = id[nl.upper[e]];
      h.tangential[std::size_t(i) * S + c] = xi;
      ++c;
    }
    h.count[i] = c;
  }
  return overflow < n ? overflow : -1;
}

// Per-particle slots -> the entries of a freshly built list (same slot order
// as the particles).
// `touching` is set where history was found, so that a contact that has
// ended by the next evaluation gets its history cleared.
template <class T>
void restore_history(const NeighborList& nl, const std::vector<std::int32_t>& id, const ContactHistory<T>& h,
                     std::vector<Vec3<T>>& pair_tangential, std::vector<std::uint8_t>& touching) {
  const std::int64_t n = static_cast<std::int64_t>(h.count.size());
  const int S = h.slots;
  pair_tangential.resize(nl.upper.size());
  touching.resize(nl.upper.size());
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int32_t* partner = h.partner.data() + std::size_t(i) * S;
    for (std::int32_t e = nl.upper_offset[i]; e < nl.upper_offset[i + 1]; ++e) {
      const std::int32_t idj = id[nl.upper[e]];
      Vec3<T> xi{0, 0, 0};
      for (int s = 0; s < h.count[i]; ++s)
        if (partner[s] == idj) {
          xi = h.tangential[std::size_t(i) * S + s];
          break;
        }
      pair_tangential[e] = xi;
      touching[e] = !(xi.x == T(0) && xi.y == T(0) && xi.z == T(0));
    }
  }
}

}  // namespace mixstress
