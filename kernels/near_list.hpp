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
// the next build, and the gather adds only the shares of touching pairs
// (PairBuffers::share_touching, set from the touching flags at each build
// and updated by the pair pass when a contact begins or ends).
//
// The partners' shares are stored in the order of the partner rows
// (PairBuffers::force_j[k] for partner slot k), so the gather reads them in
// order; the pair pass writes each contact's share at `share[q]`. The
// history and touching flags are copied into near order at each build
// (put_back copies them out), so the pair pass reads its entries in order.
#include <cstdint>
#include <limits>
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
  std::vector<std::uint8_t> keep;  // per neighbour-list entry, scratch
  std::vector<std::int32_t> slot;  // per neighbour-list entry: its place in the owner rows, scratch
  std::int64_t builds = 0;
  bool current = false;  // built from the neighbour list as it is now
  // The largest distance, in blocks of kPairBlock, between a near entry's
  // owner and partner: the finish pass on a block needs the pair pass on
  // the blocks this far on either side (host/openmp/force_pass.hpp).
  std::int64_t block_reach = 0;
  // Partners from this slot on are images (NeighborList's head): their
  // shares are not gathered, so they set no reach.
  std::int64_t first_image = std::numeric_limits<std::int32_t>::max();

  std::int64_t size() const { return upper_offset.empty() ? 0 : upper_offset.back(); }

  // Room for `entries` near entries in every per-entry array (the
  // neighbour list's size bounds the near list's), so that a build does not
  // reallocate: the pages of a fresh allocation fault in at ~25k cycles per
  // 4 KB on this VM, 10-18 ms for these arrays, which a near build without
  // them takes ~0.4 ms.
  void reserve(std::size_t entries, PairBuffers<T>& buffers) {
    for (auto* v : {&entry, &owner, &partner, &share, &lower, &lower_owner}) v->reserve(entries + 1);
    touch_reach2.reserve(entries + 1);
    for (auto* v : {&buffers.force_j, &buffers.torque_j}) v->reserve(entries);
    buffers.near_tangential.reserve(entries * std::size_t(buffers.points));
    buffers.near_touching.reserve(entries * std::size_t(buffers.points));
    buffers.share_touching.reserve(entries);
  }

  // Pairs with centre distance < r_i + r_j + shell. Every touching entry is
  // near (it overlaps) and gets its share from the next pair pass; the
  // shares' touching flags are those of the last evaluation. A touching
  // entry left out (which cannot happen) would lose its history. The
  // per-entry buffers are sized for `nl` (PairBuffers::fit after its build)
  // and hold the history (put_back before a rebuild).
  //
  // A build is in phases over ranges of particles, one range per worker
  // (host/openmp/near_build.hpp runs them): (a) which of a range's entries
  // are near (mark_rows), then after all have marked (b) how many of its
  // partner slots are kept (count_kept_lower), then once (size_arrays),
  // then from the counts of the ranges before it (c) its places in the
  // compacted rows (place_rows_of), then after all have placed (d) the share
  // index, history and touching flags of its entries (copy_entry_state).
  // The lists are the same for any split (a kept entry's place is the count
  // of kept ones before it), and each worker writes the rows its own pair
  // pass reads next.
  void start_build(const NeighborList& nl, std::int64_t n, int workers, PairBuffers<T>& buffers) {
    const std::int64_t m = static_cast<std::int64_t>(nl.upper.size());
    const std::int64_t ml = static_cast<std::int64_t>(nl.lower.size());
    ++builds;
    reserve(std::size_t(m), buffers);
    keep.resize(m + 1);
    slot.resize(m + 1);
    lower_slot_place.resize(ml + 1);
    upper_offset.resize(n + 1);
    lower_offset.resize(n + 1);
    kept_upper.assign(std::size_t(workers) + 1, 0);
    kept_lower.assign(kept_upper.size(), 0);
  }
  // (a) keep[e] for the entries of particles [i0, i1), and how many are kept.
  void mark_rows(const NeighborList& nl, const ParticleStore<T>& store, T shell, PairBuffers<T>& buffers, int worker, std::int64_t i0,
                 std::int64_t i1) {
    kept_upper[std::size_t(worker) + 1] = mark_kept(nl, store, shell, buffers, nl.upper_offset[i0], nl.upper_offset[i1]);
  }
  // (a) by the caller's test near(i, j) of an entry's owner and partner in
  // place of the centre distance (rods: the exact distance of the capsules,
  // host/contact_lists.hpp).
  template <class Near>
  void mark_rows_by(const NeighborList& nl, Near&& near, PairBuffers<T>& buffers, int worker, std::int64_t i0, std::int64_t i1) {
    const std::int64_t e0 = nl.upper_offset[i0], e1 = nl.upper_offset[i1];
    const std::int32_t* __restrict ow = nl.owner.data(), * __restrict pa = nl.upper.data();
    for (std::int64_t e = e0; e < e1; ++e) keep[e] = near(ow[e], pa[e]);
    kept_upper[std::size_t(worker) + 1] = count_kept(buffers, e0, e1);
  }
  // (b) How many of the lower slots of particles [i0, i1) point to kept entries.
  void count_kept_lower(const NeighborList& nl, int worker, std::int64_t i0, std::int64_t i1) {
    std::int64_t kl = 0;
    const std::int32_t* __restrict low = nl.lower.data();
    const std::uint8_t* __restrict kp = keep.data();
    for (std::int64_t s = nl.lower_offset[i0]; s < nl.lower_offset[i1]; ++s) kl += kp[low[s]];
    kept_lower[std::size_t(worker) + 1] = kl;
  }
  // Once, between (b) and (c): the near arrays and the per-slot buffers,
  // for the entries kept.
  void size_arrays(PairBuffers<T>& buffers) {
    // Sized exactly, as the lists of the serial build were: an upper
    // bound (the neighbour list's sizes) made the pair pass 2-3 % slower
    // on one thread (a different layout of its streams in memory).
    std::int64_t size_near = 0;
    for (std::size_t u = 1; u < kept_upper.size(); ++u) size_near += kept_upper[u];
    const std::size_t sz = std::size_t(size_near);
    for (auto* v : {&entry, &owner, &partner, &share, &lower, &lower_owner}) v->resize(sz + 1);
    touch_reach2.resize(sz + 1);
    buffers.force_j.resize(sz);
    buffers.torque_j.resize(sz);
    buffers.near_tangential.resize(sz * std::size_t(buffers.points));
    buffers.near_touching.resize(sz * std::size_t(buffers.points));
    buffers.share_touching.resize(sz);
  }
  // (c) The owner and partner rows of particles [i0, i1), worker `worker`
  // of `workers`, at their places. Returns the largest distance in blocks
  // between an owner and a partner of the range's near entries.
  std::int64_t place_rows_of(const NeighborList& nl, const ParticleStore<T>& store, int worker, int workers, std::int64_t i0,
                             std::int64_t i1) {
    std::int64_t qu = 0, ql = 0;  // this range's first places
    for (int u = 0; u <= worker; ++u) {
      qu += kept_upper[std::size_t(u)];
      ql += kept_lower[std::size_t(u)];
    }
    place_upper(nl, store, i0, i1, qu);
    place_lower(nl, i0, i1, ql);
    if (worker == workers - 1) {
      const std::size_t n = upper_offset.size() - 1;
      upper_offset[n] = static_cast<std::int32_t>(qu + kept_upper[std::size_t(worker) + 1]);
      lower_offset[n] = static_cast<std::int32_t>(ql + kept_lower[std::size_t(worker) + 1]);
    }
    return block_reach_of(qu, qu + kept_upper[std::size_t(worker) + 1]);
  }
  // (d) The share index, history and touching flags of the near entries of
  // worker `worker`'s range, from the neighbour list's entries.
  void copy_entry_state(const NeighborList& nl, PairBuffers<T>& buffers, int worker) {
    std::int64_t q0 = 0;
    for (int u = 0; u <= worker; ++u) q0 += kept_upper[std::size_t(u)];
    const std::int64_t q1 = q0 + kept_upper[std::size_t(worker) + 1];
    with_points(buffers.points, [&](auto K) { copy_entry_points<K()>(nl, buffers, q0, q1); });
  }
  // After the phases: the largest block distance of any range.
  void finish_build(std::int64_t reach) {
    block_reach = reach;
    current = true;
  }

  // The near entries' history and touching flags of particles [i0, i1) back
  // into the per-entry arrays of the neighbour list (before the near list is
  // rebuilt or the history stashed). The other entries hold no contact there
  // already. Each near entry has its own neighbour-list entry: no two writes
  // meet.
  void put_back_rows(PairBuffers<T>& buffers, std::int64_t i0, std::int64_t i1) const {
    with_points(buffers.points, [&](auto K) { put_back_points<K()>(buffers, upper_offset[i0], upper_offset[i1]); });
  }

  // Before the neighbour list is rebuilt (its entries are what `entry` indexes).
  void invalidate() { current = false; }

 private:
  // The largest distance in blocks between an owner and a partner of the
  // entries [q0, q1).
  std::int64_t block_reach_of(std::int64_t q0, std::int64_t q1) const {
    std::int64_t reach = 0;
    const std::int32_t* __restrict ow = owner.data();
    const std::int32_t* __restrict pa = partner.data();
    for (std::int64_t q = q0; q < q1; ++q) {
      const std::int64_t d = pa[q] >= first_image ? 0 : ow[q] / kPairBlock - pa[q] / kPairBlock;
      reach = std::max(reach, d < 0 ? -d : d);
    }
    return reach;
  }
  template <int K>
  void copy_entry_points(const NeighborList& nl, PairBuffers<T>& buffers, std::int64_t q0, std::int64_t q1) {
    const std::int32_t* __restrict ent = entry.data();
    const std::int32_t* __restrict lslot = nl.lower_slot.data();
    const std::int32_t* __restrict place = lower_slot_place.data();
    std::int32_t* __restrict sh = share.data();
    Vec3<T>* __restrict near_h = buffers.near_tangential.data();
    std::uint8_t* __restrict near_t = buffers.near_touching.data();
    std::uint8_t* __restrict share_t = buffers.share_touching.data();
    const Vec3<T>* __restrict h = buffers.tangential.data();
    const std::uint8_t* __restrict touching = buffers.touching.data();
    for (std::int64_t q = q0; q < q1; ++q) {
      const std::int32_t e = ent[q];
      const std::int32_t k = place[lslot[e]];
      sh[q] = k;
      std::uint8_t any = 0;
      for (int c = 0; c < K; ++c) {
        near_h[q * K + c] = h[std::int64_t(e) * K + c];
        near_t[q * K + c] = touching[std::int64_t(e) * K + c];
        any |= touching[std::int64_t(e) * K + c];
      }
      share_t[k] = any;  // each slot is one entry's: written once
    }
  }
  template <int K>
  void put_back_points(PairBuffers<T>& buffers, std::int64_t q0, std::int64_t q1) const {
    const std::int32_t* __restrict ent = entry.data();
    Vec3<T>* __restrict h = buffers.tangential.data();
    std::uint8_t* __restrict touching = buffers.touching.data();
    const Vec3<T>* __restrict near_h = buffers.near_tangential.data();
    const std::uint8_t* __restrict near_t = buffers.near_touching.data();
    for (std::int64_t q = q0; q < q1; ++q)
      for (int c = 0; c < K; ++c) {
        h[std::int64_t(ent[q]) * K + c] = near_h[q * K + c];
        touching[std::int64_t(ent[q]) * K + c] = near_t[q * K + c];
      }
  }

  std::vector<std::int32_t> lower_slot_place;        // per neighbour-list lower slot: its place in the partner rows, scratch
  std::vector<std::int64_t> kept_upper, kept_lower;  // per worker (from 1): kept owner and partner slots

  // keep[e] for the entries [e0, e1): near or not (a flat loop, vectorised
  // with gathers). Returns how many are kept.
  std::int64_t mark_kept(const NeighborList& nl, const ParticleStore<T>& store, T shell, PairBuffers<T>& buffers, std::int64_t e0,
                         std::int64_t e1) {
    const Vec3<T>* __restrict x = store.position.data();
    const T* __restrict r = store.radius.data();
    const std::int32_t* __restrict ow = nl.owner.data(), * __restrict pa = nl.upper.data();
    std::uint8_t* __restrict out = keep.data();
#pragma GCC ivdep
    for (std::int64_t e = e0; e < e1; ++e) {
      const std::int32_t i = ow[e], j = pa[e];
      const T reach = r[i] + r[j] + shell;
      out[e] = norm2(x[i] - x[j]) < reach * reach;
    }
    return count_kept(buffers, e0, e1);
  }
  // How many of the entries [e0, e1) are kept; a touching one that is not
  // loses its history.
  std::int64_t count_kept(PairBuffers<T>& buffers, std::int64_t e0, std::int64_t e1) {
    const std::uint8_t* __restrict out = keep.data();
    std::int64_t kept = 0;
    std::uint8_t* __restrict touching = buffers.touching.data();
    const std::int64_t K = buffers.points;
    for (std::int64_t e = e0; e < e1; ++e) {
      kept += out[e];
      for (std::int64_t c = 0; c < K; ++c)
        if (touching[e * K + c] > out[e]) {  // never taken in practice: a touching pair is near
          touching[e * K + c] = 0;
          buffers.tangential[e * K + c] = {0, 0, 0};
        }
    }
    return kept;
  }

  // Places of the rows of particles [i0, i1) (items in_offset[i0] ..
  // in_offset[i1]) compacted from place q on, branch-free (keep is close to
  // a coin toss): place[k] = q + kept items before k, and out_offset[i] the
  // place of row i's first item. Returns the end of the items to copy: the
  // range's trailing dropped items are left out (their place is the next
  // thread's first).
  template <class Kept>
  static std::int64_t place_rows(const std::int32_t* __restrict in_offset, std::int64_t i0, std::int64_t i1, std::int64_t q, Kept kept,
                                 std::int32_t* __restrict place, std::int32_t* __restrict out_offset) {
    const std::int64_t k0 = in_offset[i0], k1 = in_offset[i1];
    std::int32_t p = static_cast<std::int32_t>(q);
    for (std::int64_t k = k0; k < k1; ++k) {
      place[k] = p;
      p += kept(k);
    }
    for (std::int64_t i = i0; i < i1; ++i) out_offset[i] = in_offset[i] < k1 ? place[in_offset[i]] : p;
    std::int64_t end = k1;
    while (end > k0 && !kept(end - 1)) --end;
    return end;
  }

  // The owner rows of particles [i0, i1), from place q on. Every entry up to
  // the last kept one is written to its place; a dropped one is overwritten
  // by the next kept one.
  void place_upper(const NeighborList& nl, const ParticleStore<T>& store, std::int64_t i0, std::int64_t i1, std::int64_t q) {
    const std::uint8_t* __restrict kp = keep.data();
    std::int32_t* __restrict sl = slot.data();
    const std::int64_t e0 = nl.upper_offset[i0];
    const std::int64_t e1 = place_rows(
        nl.upper_offset.data(), i0, i1, q, [kp](std::int64_t e) { return kp[e]; }, sl, upper_offset.data());
    const std::int32_t* __restrict ow = nl.owner.data(), * __restrict pa = nl.upper.data();
    const T* __restrict r = store.radius.data();
    std::int32_t* __restrict ent = entry.data(), * __restrict own = owner.data(), * __restrict par = partner.data();
    T* __restrict reach2 = touch_reach2.data();
    for (std::int64_t e = e0; e < e1; ++e) {
      const std::int32_t k = sl[e];
      ent[k] = static_cast<std::int32_t>(e);
      own[k] = ow[e];
      par[k] = pa[e];
      const T rsum = r[ow[e]] + r[pa[e]];
      reach2[k] = rsum * rsum;
    }
  }

  // The partner rows of particles [i0, i1) likewise; the place of every
  // lower slot of the range is kept for the share index.
  void place_lower(const NeighborList& nl, std::int64_t i0, std::int64_t i1, std::int64_t q) {
    const std::uint8_t* __restrict kp = keep.data();
    const std::int32_t* __restrict low = nl.lower.data();
    std::int32_t* __restrict sl = lower_slot_place.data();
    const std::int64_t s0 = nl.lower_offset[i0];
    const std::int64_t s1 = place_rows(
        nl.lower_offset.data(), i0, i1, q, [kp, low](std::int64_t s) { return kp[low[s]]; }, sl, lower_offset.data());
    const std::int32_t* __restrict low_owner = nl.lower_owner.data();
    std::int32_t* __restrict lo = lower.data(), * __restrict lo_owner = lower_owner.data();
    for (std::int64_t s = s0; s < s1; ++s) {
      const std::int32_t k = sl[s];
      lo[k] = static_cast<std::int32_t>(s);
      lo_owner[k] = low_owner[s];
    }
  }
};

}  // namespace mixstress
