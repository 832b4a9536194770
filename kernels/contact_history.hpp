#pragma once
// Contact history (the tangential spring of each touching contact point).
//
// Between neighbour-list builds the history of point k of pair entry e
// lives in the dense per-pair array `pair_tangential[e * K + k]` (K points
// per pair, PairBuffers::points), next to the pair's other data, which is
// what the force loop touches every step. Across a rebuild it is kept per
// particle in fixed slots keyed by (the partner's persistent id, the point
// index), which the sort permutes with the particles (GPU style: no maps,
// no pointers): stash (pair entries -> slots) before the sort, restore
// (slots -> the new list's entries) after the build. A zero displacement
// means "no history", so only non-zero points take a slot, and a new
// contact starts from zero either way (a rod's touching points are kept
// too, stash_history_rows). More such points than slots is an error, not a
// loss.
//
// The key of point k with partner id j is j * K + k: for one point per pair
// (spheres) it is the partner's id, as in the state files of earlier
// versions. The kernels below run over a range of particles [i0, i1); each
// writes only its own particles' slots or entries, so any split of the
// range over threads gives the same result (host/openmp/contact_history_pass.hpp).
#include <cstdint>
#include <vector>

#include "neighbor_list.hpp"
#include "vec3.hpp"

namespace mixstress {

template <class T>
struct ContactHistory {
  int slots = 16;                     // per particle; overflow is an error
  std::vector<std::int32_t> count;    // n
  std::vector<std::int32_t> partner;  // n x slots, key of the partner's point: persistent id * points + point index
  std::vector<Vec3<T>> tangential;    // n x slots, m, tangential spring displacement

  void resize(std::size_t n) {
    count.resize(n, 0);
    partner.resize(n * slots, -1);
    tangential.resize(n * slots, Vec3<T>{0, 0, 0});
  }
};

// The slot key of point k with the partner of persistent id `id`.
template <int K>
constexpr std::int32_t history_key(std::int32_t id, int k) {
  return id * K + k;
}

// Pair entries -> per-particle slots for the particles [i0, i1). Returns the
// smallest of them whose points did not fit, or i1. With `touching` (the
// rods', K = 2), a touching point takes a slot even with a zero spring (a
// frictionless contact's): the touching flags are state there (a pair in
// the two-point regime stays in it, rod_pair_pass.hpp), which a rebuild or
// a saved state must not lose. The spheres' flags are derived (nullptr).
template <int K, class T>
std::int64_t stash_history_rows(const NeighborList& nl, const Vec3<T>* pair_tangential, const std::uint8_t* touching,
                                const std::int32_t* id, ContactHistory<T>& h, std::int64_t i0, std::int64_t i1) {
  const int S = h.slots;
  for (std::int64_t i = i0; i < i1; ++i) {
    int c = 0;
    for (std::int32_t e = nl.upper_offset[i]; e < nl.upper_offset[i + 1]; ++e)
      for (int k = 0; k < K; ++k) {
        const Vec3<T> xi = pair_tangential[std::size_t(e) * K + k];
        const bool kept = touching != nullptr && touching[std::size_t(e) * K + k] != 0;
        if (!kept && xi.x == T(0) && xi.y == T(0) && xi.z == T(0)) continue;
        if (c == S) {
          h.count[i] = c;
          return i;
        }
        h.partner[std::size_t(i) * S + c] = history_key<K>(id[nl.upper[e]], k);
        h.tangential[std::size_t(i) * S + c] = xi;
        ++c;
      }
    h.count[i] = c;
  }
  return i1;
}

// Per-particle slots -> the entries of a freshly built list (same slot order
// as the particles), for the particles [i0, i1). `touching` is set where
// history was found (a stashed point: a non-zero spring, or a rod's
// touching point), so that a contact that has ended by the next evaluation
// gets its history cleared.
template <int K, class T>
void restore_history_rows(const NeighborList& nl, const std::int32_t* id, const ContactHistory<T>& h, Vec3<T>* pair_tangential,
                          std::uint8_t* touching, std::int64_t i0, std::int64_t i1) {
  const int S = h.slots;
  for (std::int64_t i = i0; i < i1; ++i) {
    const std::int32_t* partner = h.partner.data() + std::size_t(i) * S;
    for (std::int32_t e = nl.upper_offset[i]; e < nl.upper_offset[i + 1]; ++e)
      for (int k = 0; k < K; ++k) {
        const std::int32_t key = history_key<K>(id[nl.upper[e]], k);
        Vec3<T> xi{0, 0, 0};
        bool found = false;
        for (int s = 0; s < h.count[i]; ++s)
          if (partner[s] == key) {
            xi = h.tangential[std::size_t(i) * S + s];
            found = true;
            break;
          }
        pair_tangential[std::size_t(e) * K + k] = xi;
        touching[std::size_t(e) * K + k] = found;
      }
  }
}

}  // namespace mixstress
