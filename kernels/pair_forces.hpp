#pragma once
// Particle-particle forces: each pair is computed once by its owner, which
// sums its own share and writes the partner's share into a per-pair buffer;
// the gather pass then adds those shares in neighbour-list order. No atomics,
// and the summation order does not depend on the thread count. Only the
// entries of the near list (near_list.hpp) are tested.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "parallel.hpp"
#include "contact_lanes.hpp"
#include "contact_model.hpp"
#include "near_list.hpp"
#include "neighbor_list.hpp"
#include "pair_buffers.hpp"
#include "pair_lane_io.hpp"
#include "particle_store.hpp"
#include "simd.hpp"
#include "sphere_contact.hpp"
#include "stress_estimators.hpp"

namespace mixstress {

// A contact that just ended (rare): its history cleared, its share no
// longer gathered.
template <bool History, class T>
MIXSTRESS_INLINE void end_contact(const PairView<T>& buf, const std::int32_t* __restrict share, std::int32_t q) {
  if constexpr (History) buf.tangential[q] = {0, 0, 0};
  buf.share_touching[share[q]] = 0;
}

// Step (1b) of the pair pass: the touching near entries [q_first, q_last)
// (touch[q - q_first] is 0 or 1) listed into `list`, their touching flags
// updated (and the partner slot's), and a contact that has just ended
// cleared. Returns the count.
// Portable: a branch-free serial compaction (every entry is written, only a
// touching one advances the list; whether an entry touches is close to a
// coin toss). AVX-512: 16 entries at a time with a compress instruction (the
// serial one cost 4 cycles per entry); `list` needs room for 16 more.
template <bool History, class T>
std::int64_t list_touching(const PairView<T>& buf, const std::int32_t* __restrict share, const std::uint8_t* __restrict touch,
                           std::int32_t q_first, std::int32_t q_last, std::int32_t* __restrict list) {
  std::int64_t count = 0;
#ifdef MIXSTRESS_AVX512
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (std::int32_t q = q_first; q < q_last; q += 16) {
    const std::int32_t m = q_last - q < 16 ? q_last - q : 16;
    const __mmask16 live = static_cast<__mmask16>((1u << m) - 1u);
    const __m128i now = _mm_maskz_loadu_epi8(live, touch + (q - q_first));
    const __m128i before = _mm_maskz_loadu_epi8(live, buf.touching + q);
    const __mmask16 t = _mm_test_epi8_mask(now, now);
    const __mmask16 b = _mm_test_epi8_mask(before, before);
    unsigned ended = static_cast<unsigned>(b & ~t), began = static_cast<unsigned>(t & ~b);
    for (; ended != 0; ended &= ended - 1) end_contact<History>(buf, share, q + __builtin_ctz(ended));
    for (; began != 0; began &= began - 1) buf.share_touching[share[q + __builtin_ctz(began)]] = 1;
    _mm_mask_storeu_epi8(buf.touching + q, live, now);
    _mm512_storeu_si512(list + count, _mm512_maskz_compress_epi32(t, _mm512_add_epi32(_mm512_set1_epi32(q), iota)));
    count += __builtin_popcount(static_cast<unsigned>(t));
  }
#else
  for (std::int32_t q = q_first; q < q_last; ++q) {
    const std::uint8_t t = touch[q - q_first];
    if (buf.touching[q] > t) end_contact<History>(buf, share, q);
    if (buf.touching[q] < t) buf.share_touching[share[q]] = 1;
    buf.touching[q] = t;
    list[count] = q;
    count += t;
  }
#endif
  return count;
}

// What every block of the pair pass reads: views of the particle and pair
// arrays and the near list, and the model's per-pair constants.
template <class T, class Model>
struct PairPassArgs {
  ParticleView<T> p;
  PairView<T> buf;
  const std::int32_t* near_offset;  // per particle + 1: its upper near entries
  const std::int32_t* owner;
  const std::int32_t* partner;
  const T* reach2;
  const std::int32_t* share;
  const typename Model::template Constants<T>* constants;
  int materials;
  std::int64_t n;
  ContactClock<T> clock;
  bool has_images = false;  // partners from n on are images (a periodic half vessel)
};

// A pair block's touching pairs, and of them those with an image partner
// (counted by both particles of the pair across the seam).
struct PairBlockCounts {
  std::int64_t touching = 0, with_image = 0;
};

// The pair pass on block b: writes the force and torque of its particles
// (overwrites: this is the first contribution of a step), the partners'
// shares, and the pairs' history in place; returns its touching pairs. (1)
// test the block's near entries and list the touching ones into the
// thread's lanes (1a-c), (2) evaluate the contact law over the lanes
// (vectorised, contact_lanes.hpp), (3) write the partners' shares and sum
// each particle's own, in list order, so the sums do not depend on the
// thread count. `largest_overlap` (m) is raised to the block's largest.
template <class Model, class T>
MIXSTRESS_INLINE PairBlockCounts pair_block(const PairPassArgs<T, Model>& a, std::int64_t b, const ContactLanes<T>& lanes,
                                            T& largest_overlap) {
  // Private copies of the views: the lanes' stores could otherwise alias
  // the shared ones, and every pointer would be reloaded per pair.
  const ParticleView<T> p = a.p;
  const PairView<T> buf = a.buf;
  const std::int32_t* __restrict owner = a.owner;
  const std::int32_t* __restrict partner = a.partner;
  const T* __restrict reach2 = a.reach2;
  const std::int32_t* __restrict share = a.share;
  const std::int32_t* __restrict near_offset = a.near_offset;
  const ContactLanes<T> l = lanes;
  const std::int64_t first = b * kPairBlock, last = std::min(a.n, first + kPairBlock);
  // The owners' sums straight in the block's force and torque (in L1:
  // a copy from a scratch array cost two memcpy calls per block).
  Vec3<T>* __restrict acc_f = p.force + first;
  Vec3<T>* __restrict acc_t = p.torque + first;
  // (Two fills: a chained assignment reloads each element it stored.)
  std::fill(acc_f, acc_f + (last - first), Vec3<T>{0, 0, 0});
  std::fill(acc_t, acc_t + (last - first), Vec3<T>{0, 0, 0});
  PairBlockCounts counts;
  // The block's near entries in rounds of at most kLaneChunk (one round
  // unless a block has an extreme number of near pairs).
  for (std::int32_t q_first = near_offset[first]; q_first < near_offset[last]; q_first += kLaneChunk) {
    const std::int32_t q_last = std::min<std::int32_t>(near_offset[last], q_first + kLaneChunk);
    // (1a) Which near entries touch, as one flat loop (GCC vectorises it
    // with gathers; Clang keeps it scalar, and forcing its gathers made the
    // benchmark 8 % slower), then (1b) the touching ones listed (list_touching).
    std::uint8_t* __restrict touch = l.touch;
#pragma GCC ivdep
    for (std::int32_t q = q_first; q < q_last; ++q) {
      const std::int32_t i = owner[q], j = partner[q];
      touch[q - q_first] = norm2(p.position[i] - p.position[j]) < reach2[q];
    }
    std::int32_t* __restrict listed = l.near_entry();
    const std::int64_t count = list_touching<Model::has_history>(buf, share, touch, q_first, q_last, listed);
    // (1c) The touching pairs' data into the lanes.
    const PairRound round{owner, partner, share, listed, count};
    copy_to_lanes<Model::has_history>(p, buf, round, a.materials, l);
    evaluate_lanes<Model>(l, count, a.constants, a.clock);
    largest_overlap = lanes_max(l.overlap(), count, largest_overlap);
    counts.touching += count;
    if (a.has_images)
      for (std::int64_t k = 0; k < count; ++k) counts.with_image += partner[listed[k]] >= a.n;
    // (3) Each contact's shares, in list order: the partner's into its
    // slot, the owner's added to its force and torque. Flat loops: a
    // loop per owner would mispredict its exit at nearly every particle.
    write_shares<Model::has_history>(buf, round, l, first, acc_f, acc_t);
  }
  return counts;
}

// Adds the particle-particle part of particle i's contact stress sum
// sum_c f_c (x) l_c (f: force on the particle, l: centre to contact point), and
// if alt is set the other estimators' sums (kernels/stress_estimators.hpp),
// from the forces of the last evaluation. Diagnostic: run on sampling steps
// only (host/openmp/contact_stress.hpp runs it over the particles).
template <class T>
MIXSTRESS_INLINE void add_pair_contact_stress_of(const ParticleView<T>& p, const PairView<T>& buf, const NeighborList& nl,
                                                 const NearList<T>& near, Mat3<T>* stress, StressAlternatives<T>* alt, FaceBasis<T> basis,
                                                 std::int64_t i) {
  Mat3<T> s = stress[i];
  StressAlternatives<T> a = alt ? alt[i] : StressAlternatives<T>{};
  auto add = [&](Vec3<T> f, Vec3<T> l) {
    add_outer(s, f, l);
    if (alt) add_contact_alternatives(a, f, l, basis);
  };
  for (std::int32_t q = near.upper_offset[i]; q < near.upper_offset[i + 1]; ++q) {
    if (!buf.touching[q]) continue;
    const std::int32_t j = near.partner[q];
    const ContactGeometry<T> g = sphere_sphere_geometry(p.position[i], p.radius[i], p.position[j], p.radius[j]);
    add(-buf.force_j[near.share[q]], g.branch_i);
  }
  for (std::int32_t k = near.lower_offset[i]; k < near.lower_offset[i + 1]; ++k) {
    if (!buf.share_touching[k]) continue;
    const std::int32_t o = nl.owner[nl.lower[near.lower[k]]];
    const ContactGeometry<T> g = sphere_sphere_geometry(p.position[o], p.radius[o], p.position[i], p.radius[i]);
    add(buf.force_j[k], g.branch_j);
  }
  stress[i] = s;
  if (alt) alt[i] = a;
}

}  // namespace mixstress
