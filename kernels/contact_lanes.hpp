#pragma once
// The contact law evaluated across many contacts at once. The pair pass
// lists the touching pairs of a block of particles into "lanes" (one flat
// array per quantity, so lane k of every array is contact k) and then runs
// the model over the lanes in one branch-free loop that the compiler turns
// into SIMD code (8 contacts per AVX-512 instruction in double). A scalar
// contact is a dependent chain of ~40 operations with square roots and
// divisions; across lanes those chains run side by side (docs/performance.md).
// On a GPU a lane is a thread.
#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "contact_model.hpp"
#include "lane_arrays.hpp"
#include "simd.hpp"
#include "sphere_contact.hpp"

namespace mixstress {

// A round of the pair pass lists at most this many near entries (a block's
// entries are taken in rounds of this size; a block of 64 has ~140).
inline constexpr std::int64_t kLaneChunk = 1008;
// Room for whole vectors and the compaction's vector stores past a round's
// entries; 64 bytes past a multiple of 4 KB in double, so the fields fall on
// different cache sets.
inline constexpr std::int64_t kLaneStride = kLaneChunk + 24;

template <class T>
struct ContactLanes : LaneArrays<T, kLaneStride> {
  using B = LaneArrays<T, kLaneStride>;
  std::uint8_t* __restrict touch;  // per candidate of the round (not per listed contact)

  // Inputs, per listed contact.
  T* dx() const { return B::template field<0>(); }  // m, x_i - x_j
  T* dy() const { return B::template field<1>(); }
  T* dz() const { return B::template field<2>(); }
  T* r_i() const { return B::template field<3>(); }  // m
  T* r_j() const { return B::template field<4>(); }
  T* inv_mass_sum() const { return B::template field<5>(); }     // 1/kg, 1/m_i + 1/m_j
  T* inv_inertia_sum() const { return B::template field<6>(); }  // 1/(kg m^2)
  T* vx() const { return B::template field<7>(); }               // m/s, v_i - v_j (centres)
  T* vy() const { return B::template field<8>(); }
  T* vz() const { return B::template field<9>(); }
  T* wix() const { return B::template field<10>(); }  // rad/s
  T* wiy() const { return B::template field<11>(); }
  T* wiz() const { return B::template field<12>(); }
  T* wjx() const { return B::template field<13>(); }
  T* wjy() const { return B::template field<14>(); }
  T* wjz() const { return B::template field<15>(); }
  T* hx() const { return B::template field<16>(); }  // m, tangential spring (in: last step's, out: new)
  T* hy() const { return B::template field<17>(); }
  T* hz() const { return B::template field<18>(); }
  // Outputs.
  T* fx() const { return B::template field<19>(); }  // N on i
  T* fy() const { return B::template field<20>(); }
  T* fz() const { return B::template field<21>(); }
  T* tix() const { return B::template field<22>(); }  // N m on i
  T* tiy() const { return B::template field<23>(); }
  T* tiz() const { return B::template field<24>(); }
  T* tjx() const { return B::template field<25>(); }  // N m on j
  T* tjy() const { return B::template field<26>(); }
  T* tjz() const { return B::template field<27>(); }
  T* overlap() const { return B::template field<28>(); }  // m (the largest of a step is reported)
  // The pair table's index, the near entry, the owner's slot, where the partner's share goes.
  std::int32_t* pair_constants() const { return B::template int_field<0>(); }
  std::int32_t* near_entry() const { return B::template int_field<1>(); }
  std::int32_t* owner() const { return B::template int_field<2>(); }
  std::int32_t* share() const { return B::template int_field<3>(); }
};

// Storage for the lanes of one thread.
template <class T>
struct LaneStorage : LaneArraysStorage<T, kLaneStride, 29, 4> {
  std::vector<std::uint8_t> touch = std::vector<std::uint8_t>(std::size_t(kLaneStride), 0);

  ContactLanes<T> lanes() {
    ContactLanes<T> l;
    l.real = this->real.data();
    l.index = this->index.data();
    l.touch = touch.data();
    return l;
  }
};

// Sphere-sphere contact law over lanes [0, count): geometry from the centre
// offset, kinematics at the contact point, then the scene's model. An
// oriented shape lists its own geometry (closest points of two segments)
// into the same kind of lanes.
template <class Model, class T>
void evaluate_lanes(const ContactLanes<T>& in, std::int64_t count, const typename Model::template Constants<T>* __restrict constants,
                    ContactClock<T> clock) {
  // A local copy: the compiler must see that no store in the loop can
  // change its pointers (every field is then one register plus an offset).
  const ContactLanes<T> l = in;
  // `omp simd` would privatise the model's structs into per-lane arrays and
  // give up; ivdep lets the vectoriser see through them. Whole vectors only:
  // the lanes past `count` hold finite data (copies of the last listed
  // contact on the AVX-512 double path, else stale), so no scalar remainder
  // loop (which took 38 % of this loop's time at ~60 contacts per block).
  // Clang ignores ivdep and vectorises the loop on its own.
  const std::int64_t whole = whole_vectors<T>(count);
#pragma GCC ivdep
  for (std::int64_t k = 0; k < whole; ++k) {
    const T r_i = l.r_i()[k], r_j = l.r_j()[k];
    const ContactGeometry<T> g = sphere_sphere_geometry(Vec3<T>{l.dx()[k], l.dy()[k], l.dz()[k]}, r_i, r_j);
    const Vec3<T> wi{l.wix()[k], l.wiy()[k], l.wiz()[k]}, wj{l.wjx()[k], l.wjy()[k], l.wjz()[k]};
    ContactKinematics<T> kin;
    kin.v_rel = Vec3<T>{l.vx()[k], l.vy()[k], l.vz()[k]} + cross(wi, g.branch_i) - cross(wj, g.branch_j);
    kin.w_rel = wi - wj;
    kin.sqrt_m_eff = T(1) / std::sqrt(l.inv_mass_sum()[k]);
    kin.r_eff = r_i * r_j / (r_i + r_j);
    kin.inv_inertia_sum = l.inv_inertia_sum()[k];
    Vec3<T> xi = lane_spring(l, k);
    const ContactResult<T> r = Model::evaluate(constants[l.pair_constants()[k]], g, kin, clock, xi);
    store_lane_result(l, k, xi, r);
    l.overlap()[k] = g.overlap;
  }
}

// The largest of v[0, count) and `start`; with AVX-512 (double) by whole
// vectors, which the lanes past `count` fill with copies of listed
// contacts (copy_to_lanes), so they change nothing. Not a plain loop: a
// floating-point maximum is not vectorised without -ffast-math, and its
// chain (4 cycles a step) would cost ~2 % of the pair pass.
template <class T>
MIXSTRESS_INLINE T lanes_max(const T* __restrict v, std::int64_t count, T start) {
#ifdef MIXSTRESS_AVX512
  if constexpr (std::is_same_v<T, double>) {
    __m512d m = _mm512_set1_pd(start);
    // The masked form with every lane set: GCC 12's _mm512_max_pd (and
    // _mm512_reduce_max_pd) pass an uninitialised vector it then warns about.
    for (std::int64_t k = 0; k < whole_vectors<T>(count); k += 8) m = _mm512_mask_max_pd(m, __mmask8(0xFF), m, _mm512_loadu_pd(v + k));
    // The eight lanes by hand, for the same reason.
    alignas(64) double lane[8];
    _mm512_store_pd(lane, m);
    double best = lane[0];
    for (int c = 1; c < 8; ++c) best = std::max(best, lane[c]);
    return best;
  }
#endif
  T m[4] = {start, start, start, start};  // four chains side by side
  std::int64_t k = 0;
  for (; k + 4 <= count; k += 4)
    for (int c = 0; c < 4; ++c) m[c] = std::max(m[c], v[k + c]);
  for (; k < count; ++k) m[0] = std::max(m[0], v[k]);
  return std::max(std::max(m[0], m[1]), std::max(m[2], m[3]));
}

}  // namespace mixstress
