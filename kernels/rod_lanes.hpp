#pragma once
// The rods' pair law over many near entries at once (kernels/rod_pair_pass.hpp
// lists a block's near entries into these lanes): per entry, the capsule
// pair's closest points (capsule_capsule's pieces, capsule_geometry.hpp,
// which are free of branches), its two slots' springs carried
// (springs_from_stored) and the model at both slots, a slot that does not
// touch masked to nothing. One loop the compiler turns into SIMD code, as
// the spheres' (contact_lanes.hpp); on a GPU a lane is a thread. Most near
// entries of a rod bed touch at one point, so the second slot's law is
// mostly masked: cheaper than listing the points and copying them again.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "capsule_geometry.hpp"
#include "contact_model.hpp"
#include "lane_arrays.hpp"
#include "rigid_rotation.hpp"
#include "simd.hpp"

namespace mixstress {

// Near entries per round (a block of 64 rods of AR 3 has ~220).
inline constexpr std::int64_t kRodLaneChunk = 256;
inline constexpr std::int64_t kRodLaneStride = kRodLaneChunk + 24;

template <class T>
struct RodLanes : LaneArrays<T, kRodLaneStride> {
  using B = LaneArrays<T, kRodLaneStride>;
  // Inputs per near entry (owner i, partner j).
  T* wx() const { return B::template field<0>(); }  // m, c_i - c_j
  T* wy() const { return B::template field<1>(); }
  T* wz() const { return B::template field<2>(); }
  T* qi(int c) const { return B::real + (3 + c) * kRodLaneStride; }  // orientation w x y z
  T* qj(int c) const { return B::real + (7 + c) * kRodLaneStride; }
  T* a_i() const { return B::template field<11>(); }  // m, half lengths
  T* a_j() const { return B::template field<12>(); }
  T* r_i() const { return B::template field<13>(); }  // m
  T* r_j() const { return B::template field<14>(); }
  T* inv_mass_sum() const { return B::template field<15>(); }          // 1/kg
  T* inv_inertia_sum() const { return B::template field<16>(); }       // 1/(kg m^2), across the axes
  T* dv(int c) const { return B::real + (17 + c) * kRodLaneStride; }   // m/s, v_i - v_j
  T* w_i(int c) const { return B::real + (20 + c) * kRodLaneStride; }  // rad/s
  T* w_j(int c) const { return B::real + (23 + c) * kRodLaneStride; }
  // Per slot k: in, the stored w xi (kernels/rod_contact.hpp); out, the new one.
  T* h(int k, int c) const { return B::real + (26 + 3 * k + c) * kRodLaneStride; }
  T* was(int k) const { return B::real + (32 + k) * kRodLaneStride; }  // 1 if slot k touched, else 0
  // Outputs per entry: the sums over its touching slots.
  T* f(int c) const { return B::real + (34 + c) * kRodLaneStride; }      // N on i
  T* t_i(int c) const { return B::real + (37 + c) * kRodLaneStride; }    // N m on i
  T* t_j(int c) const { return B::real + (40 + c) * kRodLaneStride; }    // N m on j
  T* touch(int k) const { return B::real + (43 + k) * kRodLaneStride; }  // 1 if slot k touches now
  T* overlap() const { return B::template field<45>(); }                 // m, the larger touching one (0: none)
  std::int32_t* pair_constants() const { return B::template int_field<0>(); }
  // A recording evaluation's per-slot results (evaluate_rod_lanes<Model,
  // true>; zero where the slot does not touch): what = 0 the force on i
  // (scaled by the slot's weight), 1 the torque on i, 2 on j, 3 the branch
  // from i's centre, 4 from j's.
  T* slot_result(int k, int what, int c) const { return B::real + (46 + 15 * k + 3 * what + c) * kRodLaneStride; }
};

inline constexpr int kRodLaneReals = 46;
inline constexpr int kRodRecordLaneReals = 76;  // with the slots' results

template <class T, int Reals = kRodLaneReals>
struct RodLaneStorage : LaneArraysStorage<T, kRodLaneStride, Reals, 3> {  // 3 ints: the wall lanes' (rod_wall_lanes.hpp)
  RodLanes<T> lanes() {
    RodLanes<T> l;
    l.real = this->real.data();
    l.index = this->index.data();
    return l;
  }
};

template <class T>
MIXSTRESS_INLINE Vec3<T> select3(bool c, Vec3<T> a, Vec3<T> b) {
  return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z};
}

// A Vec3 in three consecutive fields (x at `x`, y and z a stride on).
template <class T>
MIXSTRESS_INLINE Vec3<T> rod_lane_vec(const T* x, std::int64_t k) {
  return {x[k], x[k + kRodLaneStride], x[k + 2 * kRodLaneStride]};
}
template <class T>
MIXSTRESS_INLINE void store_rod_lane_vec(T* x, std::int64_t k, Vec3<T> v) {
  x[k] = v.x;
  x[k + kRodLaneStride] = v.y;
  x[k + 2 * kRodLaneStride] = v.z;
}

// The law over entries [0, count) (whole vectors: the lanes past count hold
// finite stale data, their results unused). Record: also each slot's
// results (RodLanes::slot_result), for the rods' internal loads; the same
// arithmetic.
template <class Model, bool Record = false, class T>
void evaluate_rod_lanes(const RodLanes<T>& in, std::int64_t count, const typename Model::template Constants<T>* __restrict constants,
                        ParallelTolerance<T> tol, ContactClock<T> clock) {
  const RodLanes<T> l = in;
  const std::int64_t whole = whole_vectors<T>(count);
#pragma GCC ivdep
  for (std::int64_t k = 0; k < whole; ++k) {
    const Vec3<T> w0{l.wx()[k], l.wy()[k], l.wz()[k]};
    const Vec3<T> ei = body_axis(Quat<T>{l.qi(0)[k], l.qi(1)[k], l.qi(2)[k], l.qi(3)[k]});
    const Vec3<T> ej = body_axis(Quat<T>{l.qj(0)[k], l.qj(1)[k], l.qj(2)[k], l.qj(3)[k]});
    const T ri = l.r_i()[k], rj = l.r_j()[k];
    const bool was[2] = {l.was(0)[k] > T(0), l.was(1)[k] > T(0)};
    const CapsulePairPoints<T> pts = capsule_pair_points(w0, ei, ej, l.a_i()[k], l.a_j()[k], ri, rj, was[0] && was[1], tol);
    const Vec3<T> crossing = capsule_crossing_normal(ei, ej);
    ContactGeometry<T> g[2];
    T w[2];
#pragma GCC unroll 2
    for (int s = 0; s < 2; ++s) {
      g[s] = capsule_point_geometry(w0, ei, ej, pts.s[s], pts.t[s], ri, rj, crossing);
      w[s] = pts.weight[s] > T(0) && g[s].overlap > T(0) ? pts.weight[s] : T(0);
      g[s].overlap = w[s] > T(0) ? g[s].overlap : T(0);  // a masked slot's law stays finite
    }
    // springs_from_stored, both cases computed.
    const Vec3<T> h0 = rod_lane_vec(l.h(0, 0), k), h1 = rod_lane_vec(l.h(1, 0), k);
    const bool same = was[0] == (w[0] > T(0)) && was[1] == (w[1] > T(0));
    const Vec3<T> total = (was[0] ? T(1) : T(0)) * h0 + (was[1] ? T(1) : T(0)) * h1;
    const T w_sum = w[0] + w[1], inv_sum = T(1) / (w_sum > T(0) ? w_sum : T(1));
    Vec3<T> xi[2];
    xi[0] = select3(w[0] > T(0), select3(same, (T(1) / (w[0] > T(0) ? w[0] : T(1))) * h0, inv_sum * total), Vec3<T>{0, 0, 0});
    xi[1] = select3(w[1] > T(0), select3(same, (T(1) / (w[1] > T(0) ? w[1] : T(1))) * h1, inv_sum * total), Vec3<T>{0, 0, 0});
    // The points share the pair's effective mass (rod_pair_pass.hpp's head).
    ContactKinematics<T> kin;
    kin.sqrt_m_eff = T(1) / std::sqrt(l.inv_mass_sum()[k] * (w_sum > T(0) ? w_sum : T(1)));
    kin.r_eff = ri * rj / (ri + rj);
    kin.inv_inertia_sum = l.inv_inertia_sum()[k];
    const Vec3<T> dv = rod_lane_vec(l.dv(0), k), wi = rod_lane_vec(l.w_i(0), k), wj = rod_lane_vec(l.w_j(0), k);
    kin.w_rel = wi - wj;
    const auto& con = constants[l.pair_constants()[k]];
    Vec3<T> f{0, 0, 0}, ti{0, 0, 0}, tj{0, 0, 0};
#pragma GCC unroll 2
    for (int s = 0; s < 2; ++s) {
      kin.v_rel = dv + cross(wi, g[s].branch_i) - cross(wj, g[s].branch_j);
      Vec3<T> spring = xi[s];
      const ContactResult<T> r = Model::evaluate(con, g[s], kin, clock, spring);
      const bool on = w[s] > T(0);
      f += select3(on, w[s] * r.force_i, Vec3<T>{0, 0, 0});
      ti += select3(on, w[s] * r.torque_i, Vec3<T>{0, 0, 0});
      tj += select3(on, w[s] * r.torque_j, Vec3<T>{0, 0, 0});
      store_rod_lane_vec(l.h(s, 0), k, select3(on, w[s] * spring, Vec3<T>{0, 0, 0}));
      l.touch(s)[k] = on ? T(1) : T(0);
      if constexpr (Record) {
        const Vec3<T> zero{0, 0, 0};
        store_rod_lane_vec(l.slot_result(s, 0, 0), k, select3(on, w[s] * r.force_i, zero));
        store_rod_lane_vec(l.slot_result(s, 1, 0), k, select3(on, w[s] * r.torque_i, zero));
        store_rod_lane_vec(l.slot_result(s, 2, 0), k, select3(on, w[s] * r.torque_j, zero));
        store_rod_lane_vec(l.slot_result(s, 3, 0), k, select3(on, g[s].branch_i, zero));
        store_rod_lane_vec(l.slot_result(s, 4, 0), k, select3(on, g[s].branch_j, zero));
      }
    }
    store_rod_lane_vec(l.f(0), k, f);
    store_rod_lane_vec(l.t_i(0), k, ti);
    store_rod_lane_vec(l.t_j(0), k, tj);
    l.overlap()[k] = std::max(g[0].overlap, g[1].overlap);
  }
}

}  // namespace mixstress
