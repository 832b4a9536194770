#pragma once
// Second-level pair list: the neighbour-list entries whose surfaces are
// closer than a thin shell (a tenth of the skin by default). The neighbour
// list (skin ~0.1 d) is built from the cell list a few times per thousand
// steps and holds ~4 candidates per touching pair; the near list is built
// from it whenever any particle may have moved half the shell since its last
// build (every few tens of steps), and holds two thirds of the candidates in
// a dense bed (gaps there are mostly tiny). The pair pass tests and the
// gather reads only near entries.
//
// Results do not depend on the shell: a pair left out cannot touch before
// the next build, and a near entry that does not touch contributes an exact
// zero share (the shares are zeroed at each near build and a share whenever
// its contact ends), which leaves every sum unchanged (sums start from +0).
//
// The partners' shares are stored in the order of the partner rows
// (PairBuffers::force_j[k] for partner slot k), so the gather streams them;
// the pair pass writes each contact's share at `share[q]`. The history and
// touching flags are copied into near order at each build (put_back copies
// them out), so the pair pass reads its entries in order.
#include <omp.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "neighbor_list.hpp"
#include "pair_buffers.hpp"
#include "parallel.hpp"
#include "particle_store.hpp"

namespace mixstress {

template <class T>
struct NearList {
  // Owner rows: entries upper_offset[i] .. upper_offset[i+1] of particle i,
  // in neighbour-list order. Per near entry: the neighbour-list entry (index
  // of the per-pair buffers), its owner and its partner.
  std::vector<std::int32_t> upper_offset, entry, owner, partner;
  // Per near entry, m^2: (r_i + r_j)^2, touching below it (read
  // contiguously instead of from both particles; sizes are fixed in a run).
  std::vector<T> touch_reach2;
  // Partner rows: lower slots (NeighborList::lower positions, where the
  // partner's share is written) in lower-row order, and the particle whose
  // row each belongs to.
  std::vector<std::int32_t> lower_offset, lower, lower_owner;
  // Per near entry: its partner slot (the index of its share).
  std::vector<std::int32_t> share;
  std::vector<std::uint8_t> keep;   // per neighbour-list entry, scratch
  std::vector<std::int32_t> slot;   // per neighbour-list entry or lower slot: its place in the near list, scratch
  std::int64_t builds = 0;
  bool current = false;  // built from the neighbour list as it is now

  std::int64_t size() const { return upper_offset.empty() ? 0 : upper_offset.back(); }

  // Pairs with centre distance < r_i + r_j + shell. The shares are sized for
  // the new list and zeroed: every touching entry is near (it overlaps) and
  // gets its share from the next pair pass. A touching entry left out (which
  // cannot happen) would lose its history. The per-entry buffers are sized
  // for `nl` (PairBuffers::fit after its build) and hold the history
  // (put_back before a rebuild).
  void build(const NeighborList& nl, const ParticleStore<T>& store, T shell, PairBuffers<T>& buffers) {
    const std::int64_t n = static_cast<std::int64_t>(store.size());
    const std::int64_t m = static_cast<std::int64_t>(nl.upper.size());
    ++builds;
    keep.resize(m);
    slot.resize(std::max(m, std::int64_t(nl.lower.size())) + 1);
    upper_offset.resize(n + 1);
    lower_offset.resize(n + 1);
    const Vec3<T>* __restrict x = store.position.data();
    const T* __restrict r = store.radius.data();
    const std::int32_t* __restrict own = nl.owner.data();
    const std::int32_t* __restrict par = nl.upper.data();
    std::uint8_t* __restrict kp = keep.data();
    // Which entries are near: a flat loop per thread, vectorised with
    // gathers (`omp parallel for simd` left it scalar).
#pragma omp parallel if (n >= kParallelMinParticles)
    {
      const std::int64_t t = omp_get_thread_num(), team = omp_get_num_threads();
      const std::int64_t e_first = m * t / team, e_last = m * (t + 1) / team;
      // Private copies: the shared ones are reloaded after every store.
      const Vec3<T>* __restrict xp = x;
      const T* __restrict rp = r;
      const std::int32_t *__restrict ow = own, *__restrict pa = par;
      std::uint8_t* __restrict out = kp;
      const T sh = shell;
#pragma GCC ivdep
      for (std::int64_t e = e_first; e < e_last; ++e) {
        const std::int32_t i = ow[e], j = pa[e];
        const T reach = rp[i] + rp[j] + sh;
        out[e] = norm2(xp[i] - xp[j]) < reach * reach;
      }
    }
    std::uint8_t* __restrict touching = buffers.touching.data();
    for (std::int64_t e = 0; e < m; ++e)
      if (touching[e] > kp[e]) {  // never taken in practice: a touching pair is near
        touching[e] = 0;
        buffers.tangential[e] = {0, 0, 0};
      }
    // Compaction, serial and branch-free (keep is close to a coin toss): the
    // place of each entry is the count of kept ones before it; a row starts
    // at the place of its first entry.
    compact(m, [&](std::int64_t e) { return kp[e]; }, nl.upper_offset, n, upper_offset);
    entry.resize(upper_offset[n] + 1);
    owner.resize(upper_offset[n] + 1);
    partner.resize(upper_offset[n] + 1);
    touch_reach2.resize(upper_offset[n] + 1);
    for (std::int64_t e = 0; e < m; ++e) {  // a dropped entry is overwritten by the next kept one
      const std::int32_t q = slot[e];
      entry[q] = static_cast<std::int32_t>(e);
      owner[q] = own[e];
      partner[q] = par[e];
      const T rsum = r[own[e]] + r[par[e]];
      touch_reach2[q] = rsum * rsum;
    }
    const std::int64_t ml = static_cast<std::int64_t>(nl.lower.size());
    const std::int32_t* __restrict low = nl.lower.data();
    const std::int32_t* __restrict low_owner = nl.lower_owner.data();
    compact(ml, [&](std::int64_t s) { return kp[low[s]]; }, nl.lower_offset, n, lower_offset);
    lower.resize(lower_offset[n] + 1);
    lower_owner.resize(lower_offset[n] + 1);
    for (std::int64_t s = 0; s < ml; ++s) {
      const std::int32_t q = slot[s];
      lower[q] = static_cast<std::int32_t>(s);
      lower_owner[q] = low_owner[s];
    }
    // slot[] now holds the partner slots of the kept lower slots.
    const std::int64_t size_near = upper_offset[n];
    share.resize(size_near + 1);
    const std::int32_t* __restrict lower_slot = nl.lower_slot.data();
    for (std::int64_t q = 0; q < size_near; ++q) share[q] = slot[lower_slot[entry[q]]];
    // resize + memset: assign() reallocates to the exact size whenever the
    // list has grown (fresh pages, faulted in), and filled at 7 GB/s.
    buffers.force_j.resize(size_near);
    buffers.torque_j.resize(size_near);
    std::memset(buffers.force_j.data(), 0, sizeof(Vec3<T>) * std::size_t(size_near));
    std::memset(buffers.torque_j.data(), 0, sizeof(Vec3<T>) * std::size_t(size_near));
    buffers.near_tangential.resize(size_near);
    buffers.near_touching.resize(size_near);
    for (std::int64_t q = 0; q < size_near; ++q) {
      buffers.near_tangential[q] = buffers.tangential[entry[q]];
      buffers.near_touching[q] = buffers.touching[entry[q]];
    }
    current = true;
  }

  // The near entries' history and touching flags back into the per-entry
  // arrays of the neighbour list (before the near list is rebuilt or the
  // history stashed). The other entries hold no contact there already.
  void put_back(PairBuffers<T>& buffers) const {
    if (!current) return;  // never built, or the neighbour list has changed since
    const std::int64_t m = size();
    for (std::int64_t q = 0; q < m; ++q) {
      buffers.tangential[entry[q]] = buffers.near_tangential[q];
      buffers.touching[entry[q]] = buffers.near_touching[q];
    }
  }

  // Before the neighbour list is rebuilt (its entries are what `entry` indexes).
  void invalidate() { current = false; }

 private:
  // slot[k] = number of kept items before k; out_offset[i] = slot of the
  // first item of row i (rows given by in_offset).
  template <class Kept>
  void compact(std::int64_t items, Kept kept, const std::vector<std::int32_t>& in_offset, std::int64_t rows,
               std::vector<std::int32_t>& out_offset) {
    std::int32_t q = 0;
    for (std::int64_t k = 0; k < items; ++k) {
      slot[k] = q;
      q += kept(k);
    }
    slot[items] = q;
    for (std::int64_t i = 0; i <= rows; ++i) out_offset[i] = slot[in_offset[i]];
  }
};

}  // namespace mixstress
