#pragma once
// The pair pass's moves between the particle arrays and its lanes: the
// listed contacts' data into the lanes (before the law), and their results
// out (after it): the owner's share added to its force and torque, the
// partner's share and the new tangential spring stored. Portable loops, and
// for double an AVX-512 path that moves each Vec3 with one 4-wide access and
// transposes eight at a time (simd_vec3.hpp): the scalar copy was ~80
// instructions per contact. Both paths do the same arithmetic (the same bits,
// test_pair_lane_io; Simd = false selects the portable loop).
#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "contact_lanes.hpp"
#include "near_list.hpp"
#include "pair_buffers.hpp"
#include "particle_store.hpp"
#include "simd_vec3.hpp"

namespace mixstress {

// The near entries of one round of the pair pass, and where they point.
struct PairRound {
  const std::int32_t* __restrict owner;    // per near entry
  const std::int32_t* __restrict partner;  // per near entry
  const std::int32_t* __restrict share;    // per near entry: the partner's share slot
  const std::int32_t* __restrict listed;   // the touching near entries, [0, count)
  std::int64_t count;
};

// Lanes [0, count) from the listed entries; with AVX-512 (double) also the
// lanes up to whole vectors, from the last listed entry (the law evaluates
// whole vectors). Those lanes must be copies of a listed contact:
// lanes_max reads their overlaps (contact_lanes.hpp); no share or spring
// is read back from them.
template <bool History, bool Simd = true, class T>
MIXSTRESS_INLINE void copy_to_lanes(const ParticleView<T>& p, const PairView<T>& buf, const PairRound& r, int materials,
                                    const ContactLanes<T>& l) {
#ifdef MIXSTRESS_AVX512
  if constexpr (Simd && std::is_same_v<T, double>) {
    const std::int64_t whole = whole_vectors<T>(r.count);
    for (std::int64_t k0 = 0; k0 < whole; k0 += 8) {
      std::int32_t qs[8], is[8], js[8];
#pragma GCC unroll 8
      for (int c = 0; c < 8; ++c) {
        const std::int64_t k = k0 + c;
        const std::int32_t q = r.listed[std::min(k, r.count - 1)];
        const std::int32_t i = r.owner[q], j = r.partner[q];
        qs[c] = q;
        is[c] = i;
        js[c] = j;
        l.owner()[k] = i;
        l.share()[k] = r.share[q];
        l.r_i()[k] = p.radius[i];
        l.r_j()[k] = p.radius[j];
        l.inv_mass_sum()[k] = p.inv_mass[i] + p.inv_mass[j];
        l.inv_inertia_sum()[k] = p.inv_inertia[i] + p.inv_inertia[j];
        l.pair_constants()[k] = p.material[i] * materials + p.material[j];
      }
      const Vec3x8 d = transpose_to_lanes([&](int c) { return _mm256_sub_pd(load_xyz(p.position + is[c]), load_xyz(p.position + js[c])); });
      const Vec3x8 dv =
          transpose_to_lanes([&](int c) { return _mm256_sub_pd(load_xyz(p.velocity + is[c]), load_xyz(p.velocity + js[c])); });
      const Vec3x8 wi = transpose_to_lanes([&](int c) { return load_xyz(p.angular_velocity + is[c]); });
      const Vec3x8 wj = transpose_to_lanes([&](int c) { return load_xyz(p.angular_velocity + js[c]); });
      _mm512_storeu_pd(l.dx() + k0, d.x);
      _mm512_storeu_pd(l.dy() + k0, d.y);
      _mm512_storeu_pd(l.dz() + k0, d.z);
      _mm512_storeu_pd(l.vx() + k0, dv.x);
      _mm512_storeu_pd(l.vy() + k0, dv.y);
      _mm512_storeu_pd(l.vz() + k0, dv.z);
      _mm512_storeu_pd(l.wix() + k0, wi.x);
      _mm512_storeu_pd(l.wiy() + k0, wi.y);
      _mm512_storeu_pd(l.wiz() + k0, wi.z);
      _mm512_storeu_pd(l.wjx() + k0, wj.x);
      _mm512_storeu_pd(l.wjy() + k0, wj.y);
      _mm512_storeu_pd(l.wjz() + k0, wj.z);
      if constexpr (History) {
        const Vec3x8 h = transpose_to_lanes([&](int c) { return load_xyz(buf.tangential + qs[c]); });
        _mm512_storeu_pd(l.hx() + k0, h.x);
        _mm512_storeu_pd(l.hy() + k0, h.y);
        _mm512_storeu_pd(l.hz() + k0, h.z);
      } else {
        _mm512_storeu_pd(l.hx() + k0, _mm512_setzero_pd());
        _mm512_storeu_pd(l.hy() + k0, _mm512_setzero_pd());
        _mm512_storeu_pd(l.hz() + k0, _mm512_setzero_pd());
      }
    }
    return;
  }
#endif
  for (std::int64_t k = 0; k < r.count; ++k) {
    const std::int32_t q = r.listed[k];
    const std::int32_t i = r.owner[q], j = r.partner[q];
    l.owner()[k] = i;
    l.share()[k] = r.share[q];
    const Vec3<T> d = p.position[i] - p.position[j];
    const Vec3<T> dv = p.velocity[i] - p.velocity[j], wi = p.angular_velocity[i], wj = p.angular_velocity[j];
    Vec3<T> h{0, 0, 0};
    if constexpr (History) h = buf.tangential[q];
    l.dx()[k] = d.x;
    l.dy()[k] = d.y;
    l.dz()[k] = d.z;
    l.r_i()[k] = p.radius[i];
    l.r_j()[k] = p.radius[j];
    l.inv_mass_sum()[k] = p.inv_mass[i] + p.inv_mass[j];
    l.inv_inertia_sum()[k] = p.inv_inertia[i] + p.inv_inertia[j];
    l.vx()[k] = dv.x;
    l.vy()[k] = dv.y;
    l.vz()[k] = dv.z;
    l.wix()[k] = wi.x;
    l.wiy()[k] = wi.y;
    l.wiz()[k] = wi.z;
    l.wjx()[k] = wj.x;
    l.wjy()[k] = wj.y;
    l.wjz()[k] = wj.z;
    l.hx()[k] = h.x;
    l.hy()[k] = h.y;
    l.hz()[k] = h.z;
    l.pair_constants()[k] = p.material[i] * materials + p.material[j];
  }
}

// Each listed contact's results, in list order: the partner's share into
// its slot, the new spring into the near entry, the owner's share added to
// its force and torque (acc_f, acc_t: the block's, from particle `first`).
// The owners' adds stay scalar: consecutive contacts mostly share an owner,
// and a masked store does not forward to the next masked load.
template <bool History, bool Simd = true, class T>
MIXSTRESS_INLINE void write_shares(const PairView<T>& buf, const PairRound& r, const ContactLanes<T>& l, std::int64_t first,
                                   Vec3<T>* __restrict acc_f, Vec3<T>* __restrict acc_t) {
  std::int64_t k_scalar = 0;
#ifdef MIXSTRESS_AVX512
  if constexpr (Simd && std::is_same_v<T, double>) {
    const std::int64_t groups = r.count & ~std::int64_t(7);
    const __m512d sign = _mm512_set1_pd(-0.0);
    for (std::int64_t k0 = 0; k0 < groups; k0 += 8) {
      const std::int32_t* s = l.share() + k0;
      const Vec3x8 fj{_mm512_xor_pd(_mm512_loadu_pd(l.fx() + k0), sign), _mm512_xor_pd(_mm512_loadu_pd(l.fy() + k0), sign),
                      _mm512_xor_pd(_mm512_loadu_pd(l.fz() + k0), sign)};
      transpose_from_lanes(fj, [&](int c, __m512d v, __mmask8 m) { store_xyz(buf.force_j + s[c], v, m); });
      const Vec3x8 tj{_mm512_loadu_pd(l.tjx() + k0), _mm512_loadu_pd(l.tjy() + k0), _mm512_loadu_pd(l.tjz() + k0)};
      transpose_from_lanes(tj, [&](int c, __m512d v, __mmask8 m) { store_xyz(buf.torque_j + s[c], v, m); });
      if constexpr (History) {
        const std::int32_t* q = r.listed + k0;
        const Vec3x8 h{_mm512_loadu_pd(l.hx() + k0), _mm512_loadu_pd(l.hy() + k0), _mm512_loadu_pd(l.hz() + k0)};
        transpose_from_lanes(h, [&](int c, __m512d v, __mmask8 m) { store_xyz(buf.tangential + q[c], v, m); });
      }
    }
    for (std::int64_t k = 0; k < groups; ++k) {
      const std::int64_t o = l.owner()[k] - first;
      acc_f[o] += Vec3<T>{l.fx()[k], l.fy()[k], l.fz()[k]};
      acc_t[o] += Vec3<T>{l.tix()[k], l.tiy()[k], l.tiz()[k]};
    }
    k_scalar = groups;
  }
#endif
  for (std::int64_t k = k_scalar; k < r.count; ++k) {
    const std::int64_t o = l.owner()[k] - first;
    const Vec3<T> f{l.fx()[k], l.fy()[k], l.fz()[k]};
    acc_f[o] += f;
    acc_t[o] += Vec3<T>{l.tix()[k], l.tiy()[k], l.tiz()[k]};
    const std::int32_t s = l.share()[k];
    buf.force_j[s] = -f;
    buf.torque_j[s] = {l.tjx()[k], l.tjy()[k], l.tjz()[k]};
    if constexpr (History) buf.tangential[r.listed[k]] = {l.hx()[k], l.hy()[k], l.hz()[k]};
  }
}

}  // namespace mixstress
