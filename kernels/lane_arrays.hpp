#pragma once
// Flat per-contact arrays ("lanes") at a compile-time stride from one base:
// lane k of real field F is real[F * Stride + k]. A loop over the lanes then
// addresses every field from one register with constant offsets (as
// separate pointers, the then 28 fields of the pair lanes were spilled and
// reloaded at nearly every store of the lane copy: the pair pass got 13 %
// faster without them, docs/performance.md). Used by the pair lanes
// (contact_lanes.hpp) and the wall lanes (wall_lanes.hpp).
#include <cstdint>
#include <type_traits>
#include <utility>
#include <vector>

#include "contact_model.hpp"
#include "vec3.hpp"

namespace mixstress {

template <class T, std::int64_t Stride>
struct LaneArrays {
  T* __restrict real;
  std::int32_t* __restrict index;

  template <int F>
  MIXSTRESS_INLINE T* field() const {
    return real + F * Stride;
  }
  template <int F>
  MIXSTRESS_INLINE std::int32_t* int_field() const {
    return index + F * Stride;
  }
};

// Every kind of lanes names the tangential spring (hx, hy, hz: in, last
// step's; out, the new one) and the law's results (fx.. on i, tix.. on i,
// tjx.. on j) the same way; these read and write them for lane k.
template <class Lanes, class T = std::remove_pointer_t<decltype(std::declval<Lanes>().hx())>>
MIXSTRESS_INLINE Vec3<T> lane_spring(const Lanes& l, std::int64_t k) {
  return {l.hx()[k], l.hy()[k], l.hz()[k]};
}
template <class Lanes, class T>
MIXSTRESS_INLINE void store_lane_result(const Lanes& l, std::int64_t k, Vec3<T> spring, const ContactResult<T>& r) {
  l.hx()[k] = spring.x;
  l.hy()[k] = spring.y;
  l.hz()[k] = spring.z;
  l.fx()[k] = r.force_i.x;
  l.fy()[k] = r.force_i.y;
  l.fz()[k] = r.force_i.z;
  l.tix()[k] = r.torque_i.x;
  l.tiy()[k] = r.torque_i.y;
  l.tiz()[k] = r.torque_i.z;
  l.tjx()[k] = r.torque_j.x;
  l.tjy()[k] = r.torque_j.y;
  l.tjz()[k] = r.torque_j.z;
}

// Storage for one thread's lanes (fixed size, allocated once). Reals start
// at 1 so that lanes never listed, which the law evaluates to fill whole
// vectors, hold finite data.
template <class T, std::int64_t Stride, int RealFields, int IntFields>
struct LaneArraysStorage {
  std::vector<T> real = std::vector<T>(std::size_t(RealFields) * Stride, T(1));
  std::vector<std::int32_t> index = std::vector<std::int32_t>(std::size_t(IntFields) * Stride, 0);
};

}  // namespace mixstress
