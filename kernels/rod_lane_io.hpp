#pragma once
// The rods' pair pass's moves between the particle arrays and its lanes
// (kernels/rod_lanes.hpp): near entries [q_first, q_last) in, their results
// out in entry order (added to the owner's force and torque, the partner's
// share, the points' springs and touching flags stored). Portable loops,
// and for double an AVX-512 path that moves eight entries at a time (each
// Vec3, quaternion or RodPairScalars one 4-wide access, transposed into
// lanes, simd_vec3.hpp; the materials gathered, the touching flags one
// 16-byte load): the scalar copy was half the pair pass. Both paths move the same values and do the same arithmetic (the
// same bits, tests/test_rod_lanes.cpp; Simd = false selects the portable
// loop).
#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "pair_buffers.hpp"
#include "particle_store.hpp"
#include "rod_lanes.hpp"
#include "simd_vec3.hpp"

namespace mixstress {

// What the moves read: the particles, the pairs' buffers and the near
// entries' owner, partner and share slot.
// A rod's scalars that the pair law reads, side by side: one 4-wide load
// per particle where four gathers were (each a quarter of the copy), kept
// by the engine in the particles' order (fill_rod_pair_scalars after every
// sort).
template <class T>
struct alignas(4 * sizeof(T)) RodPairScalars {
  T half_length, radius, inv_mass, inv_inertia;
};
template <class T>
void fill_rod_pair_scalars(const ParticleStore<T>& s, std::vector<RodPairScalars<T>>& out) {
  out.resize(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[i] = {s.half_length[i], s.radius[i], s.inv_mass[i], s.inv_inertia[i]};
}

template <class T>
struct RodLaneSource {
  ParticleView<T> p;
  const RodPairScalars<T>* __restrict scalars;  // per particle, the store's values (fill_rod_pair_scalars)
  PairView<T> buf;                              // history and touching at near entry * 2 + point
  const std::int32_t* __restrict owner;
  const std::int32_t* __restrict partner;
  const std::int32_t* __restrict share;
  int materials;
};

struct RodPairSums {
  std::int64_t contacts = 0;     // touching points
  double largest_overlap_m = 0;  // of any point
};

template <class T>
MIXSTRESS_INLINE void copy_rod_entry(const RodLaneSource<T>& a, std::int32_t q, std::int64_t k, const RodLanes<T>& l) {
  const ParticleView<T> p = a.p;
  const std::int32_t i = a.owner[q], j = a.partner[q];
  store_rod_lane_vec(l.wx(), k, p.position[i] - p.position[j]);
  const Quat<T> qi = p.orientation[i], qj = p.orientation[j];
  const T qiv[4] = {qi.w, qi.x, qi.y, qi.z}, qjv[4] = {qj.w, qj.x, qj.y, qj.z};
  for (int c = 0; c < 4; ++c) {
    l.qi(c)[k] = qiv[c];
    l.qj(c)[k] = qjv[c];
  }
  l.a_i()[k] = p.half_length[i];
  l.a_j()[k] = p.half_length[j];
  l.r_i()[k] = p.radius[i];
  l.r_j()[k] = p.radius[j];
  l.inv_mass_sum()[k] = p.inv_mass[i] + p.inv_mass[j];
  l.inv_inertia_sum()[k] = p.inv_inertia[i] + p.inv_inertia[j];
  store_rod_lane_vec(l.dv(0), k, p.velocity[i] - p.velocity[j]);
  store_rod_lane_vec(l.w_i(0), k, p.angular_velocity[i]);
  store_rod_lane_vec(l.w_j(0), k, p.angular_velocity[j]);
  for (int s = 0; s < 2; ++s) {
    store_rod_lane_vec(l.h(s, 0), k, a.buf.tangential[std::int64_t(q) * 2 + s]);
    l.was(s)[k] = a.buf.touching[std::int64_t(q) * 2 + s] != 0 ? T(1) : T(0);
  }
  l.pair_constants()[k] = p.material[i] * a.materials + p.material[j];
}

#ifdef MIXSTRESS_AVX512
MIXSTRESS_INLINE void store_lanes3(double* x, std::int64_t k0, const Vec3x8& v) {
  _mm512_storeu_pd(x + k0, v.x);
  _mm512_storeu_pd(x + k0 + kRodLaneStride, v.y);
  _mm512_storeu_pd(x + k0 + 2 * kRodLaneStride, v.z);
}

// Eight entries from q0 = q_first + k0 (entries past q_last repeat the last).
MIXSTRESS_INLINE void copy_rod_entries8(const RodLaneSource<double>& a, std::int32_t q_first, std::int32_t q_last, std::int64_t k0,
                                        const RodLanes<double>& l) {
  const ParticleView<double> p = a.p;
  std::int32_t qs[8], is[8], js[8];
  for (int c = 0; c < 8; ++c) {
    qs[c] = std::min<std::int32_t>(q_first + std::int32_t(k0) + c, q_last - 1);
    is[c] = a.owner[qs[c]];
    js[c] = a.partner[qs[c]];
  }
  store_lanes3(l.wx(), k0,
               transpose_to_lanes([&](int c) { return _mm256_sub_pd(load_xyz(p.position + is[c]), load_xyz(p.position + js[c])); }));
  store_lanes3(l.dv(0), k0,
               transpose_to_lanes([&](int c) { return _mm256_sub_pd(load_xyz(p.velocity + is[c]), load_xyz(p.velocity + js[c])); }));
  store_lanes3(l.w_i(0), k0, transpose_to_lanes([&](int c) { return load_xyz(p.angular_velocity + is[c]); }));
  store_lanes3(l.w_j(0), k0, transpose_to_lanes([&](int c) { return load_xyz(p.angular_velocity + js[c]); }));
  for (int s = 0; s < 2; ++s)
    store_lanes3(l.h(s, 0), k0, transpose_to_lanes([&](int c) { return load_xyz(a.buf.tangential + std::int64_t(qs[c]) * 2 + s); }));
  __m512d qv[4];
  transpose4_to_lanes([&](int c) { return _mm256_loadu_pd(&p.orientation[is[c]].w); }, qv);
  for (int c = 0; c < 4; ++c) _mm512_storeu_pd(l.qi(c) + k0, qv[c]);
  transpose4_to_lanes([&](int c) { return _mm256_loadu_pd(&p.orientation[js[c]].w); }, qv);
  for (int c = 0; c < 4; ++c) _mm512_storeu_pd(l.qj(c) + k0, qv[c]);
  transpose4_to_lanes([&](int c) { return _mm256_load_pd(&a.scalars[is[c]].half_length); }, qv);
  __m512d sj[4];
  transpose4_to_lanes([&](int c) { return _mm256_load_pd(&a.scalars[js[c]].half_length); }, sj);
  _mm512_storeu_pd(l.a_i() + k0, qv[0]);
  _mm512_storeu_pd(l.a_j() + k0, sj[0]);
  _mm512_storeu_pd(l.r_i() + k0, qv[1]);
  _mm512_storeu_pd(l.r_j() + k0, sj[1]);
  _mm512_storeu_pd(l.inv_mass_sum() + k0, _mm512_add_pd(qv[2], sj[2]));
  _mm512_storeu_pd(l.inv_inertia_sum() + k0, _mm512_add_pd(qv[3], sj[3]));
  const __m256i vi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(is));
  const __m256i vj = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(js));
  const __m256i mi = _mm256_i32gather_epi32(p.material, vi, 4), mj = _mm256_i32gather_epi32(p.material, vj, 4);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(l.pair_constants() + k0),
                      _mm256_add_epi32(_mm256_mullo_epi32(mi, _mm256_set1_epi32(a.materials)), mj));
  if (q_first + k0 + 8 <= q_last) {
    // The 16 flags of 8 consecutive entries, a 16-bit word per entry: its
    // low byte slot 0, its high byte slot 1.
    const __m128i flags = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a.buf.touching + (std::int64_t(q_first) + k0) * 2));
    const __mmask8 was0 = _mm_test_epi16_mask(flags, _mm_set1_epi16(0x00FF));
    const __mmask8 was1 = _mm_test_epi16_mask(flags, _mm_set1_epi16(std::int16_t(-256)));  // 0xFF00
    _mm512_storeu_pd(l.was(0) + k0, _mm512_maskz_mov_pd(was0, _mm512_set1_pd(1.0)));
    _mm512_storeu_pd(l.was(1) + k0, _mm512_maskz_mov_pd(was1, _mm512_set1_pd(1.0)));
  } else {
    for (int c = 0; c < 8; ++c)
      for (int s = 0; s < 2; ++s) l.was(s)[k0 + c] = a.buf.touching[std::int64_t(qs[c]) * 2 + s] != 0 ? 1.0 : 0.0;
  }
}
#endif

// Near entries [q_first, q_last) into lanes 0, 1, ... (with AVX-512, up to
// whole vectors: the lanes past the entries repeat the last).
template <bool Simd = true, class T>
MIXSTRESS_INLINE void copy_to_rod_lanes(const RodLaneSource<T>& a, std::int32_t q_first, std::int32_t q_last, const RodLanes<T>& l) {
#ifdef MIXSTRESS_AVX512
  if constexpr (Simd && std::is_same_v<T, double>) {
    for (std::int64_t k0 = 0; k0 < q_last - q_first; k0 += 8) copy_rod_entries8(a, q_first, q_last, k0, l);
    return;
  }
#endif
  for (std::int32_t q = q_first; q < q_last; ++q) copy_rod_entry(a, q, q - q_first, l);
}

// The owners' sums of lanes [0, count) (entries q_first + k), touching
// flags and counts. An owner's entries are consecutive (a near list's rows),
// so each run of one owner is summed in registers and stored once: the same
// additions in the same order as one add per entry, without a store and a
// reload between them.
template <class T>
MIXSTRESS_INLINE void add_rod_owner_sums(const RodLaneSource<T> a, std::int32_t q_first, std::int64_t count, const RodLanes<T> l,
                                         RodPairSums& sums) {
  Vec3<T>* __restrict force = a.p.force;
  Vec3<T>* __restrict torque = a.p.torque;
  std::uint8_t* __restrict touching = a.buf.touching;
  std::uint8_t* __restrict share_touching = a.buf.share_touching;
  const std::int32_t* __restrict owner = a.owner + q_first;
  const std::int32_t* __restrict share = a.share + q_first;
  std::int64_t contacts = 0;
  T largest = T(0);
  for (std::int64_t k = 0; k < count;) {
    const std::int32_t i = owner[k];
    Vec3<T> f = force[i], t = torque[i];
    do {
      f += rod_lane_vec(l.f(0), k);
      t += rod_lane_vec(l.t_i(0), k);
      const std::uint8_t t0 = l.touch(0)[k] > T(0) ? 1 : 0, t1 = l.touch(1)[k] > T(0) ? 1 : 0;
      const std::int64_t q = std::int64_t(q_first) + k;
      touching[q * 2] = t0;
      touching[q * 2 + 1] = t1;
      contacts += t0 + t1;
      share_touching[share[k]] = t0 | t1;
      largest = std::max(largest, l.overlap()[k]);
      ++k;
    } while (k < count && owner[k] == i);
    force[i] = f;
    torque[i] = t;
  }
  sums.contacts += contacts;
  sums.largest_overlap_m = std::max(sums.largest_overlap_m, double(largest));
}
// Entry q's (lane k's) partner share and springs.
template <class T>
MIXSTRESS_INLINE void store_rod_entry(const RodLaneSource<T>& a, std::int32_t q, std::int64_t k, const RodLanes<T>& l) {
  const std::int32_t s = a.share[q];
  a.buf.force_j[s] = -rod_lane_vec(l.f(0), k);
  a.buf.torque_j[s] = rod_lane_vec(l.t_j(0), k);
  for (int c = 0; c < 2; ++c) a.buf.tangential[std::int64_t(q) * 2 + c] = rod_lane_vec(l.h(c, 0), k);
}

// The lanes' results of entries [q_first, q_last), in entry order (the
// owners' adds; the other stores go to distinct places).
template <bool Simd = true, class T>
MIXSTRESS_INLINE void write_rod_shares(const RodLaneSource<T>& a, std::int32_t q_first, std::int32_t q_last, const RodLanes<T>& l,
                                       RodPairSums& sums) {
  const std::int64_t count = q_last - q_first;
  std::int64_t k_scalar = 0;
#ifdef MIXSTRESS_AVX512
  if constexpr (Simd && std::is_same_v<T, double>) {
    const PairView<T> buf = a.buf;
    // Whole groups of eight: the partners' shares and the springs by
    // transposes. The owners' adds stay scalar: consecutive entries mostly
    // share an owner, and a masked store does not forward to the next
    // masked load.
    const std::int64_t groups = count & ~std::int64_t(7);
    const __m512d sign = _mm512_set1_pd(-0.0);
    for (std::int64_t k0 = 0; k0 < groups; k0 += 8) {
      const std::int32_t* s = a.share + q_first + k0;
      const Vec3x8 fj{_mm512_xor_pd(_mm512_loadu_pd(l.f(0) + k0), sign), _mm512_xor_pd(_mm512_loadu_pd(l.f(1) + k0), sign),
                      _mm512_xor_pd(_mm512_loadu_pd(l.f(2) + k0), sign)};
      transpose_from_lanes(fj, [&](int c, __m512d v, __mmask8 m) { store_xyz(buf.force_j + s[c], v, m); });
      const Vec3x8 tj{_mm512_loadu_pd(l.t_j(0) + k0), _mm512_loadu_pd(l.t_j(1) + k0), _mm512_loadu_pd(l.t_j(2) + k0)};
      transpose_from_lanes(tj, [&](int c, __m512d v, __mmask8 m) { store_xyz(buf.torque_j + s[c], v, m); });
      for (int sl = 0; sl < 2; ++sl) {
        const Vec3x8 h{_mm512_loadu_pd(l.h(sl, 0) + k0), _mm512_loadu_pd(l.h(sl, 1) + k0), _mm512_loadu_pd(l.h(sl, 2) + k0)};
        Vec3<double>* at = buf.tangential + (std::int64_t(q_first) + k0) * 2 + sl;
        transpose_from_lanes(h, [&](int c, __m512d v, __mmask8 m) { store_xyz(at + 2 * c, v, m); });
      }
    }
    k_scalar = groups;
  }
#endif
  for (std::int64_t k = k_scalar; k < count; ++k) store_rod_entry(a, q_first + std::int32_t(k), k, l);
  add_rod_owner_sums(a, q_first, count, l, sums);
}

}  // namespace mixstress
