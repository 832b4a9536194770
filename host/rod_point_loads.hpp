#pragma once
// The loads on every rod at one force evaluation, point by point: what the
// rods' internal loads are computed from (kernels/rod_internal_loads.hpp).
// Recorded just before the force pass evaluates the same state
// (RodSimulation::step_recording): the pair law evaluated with each slot's
// results kept (evaluate_rod_lanes<Model, true>) and the wall points
// listed and evaluated as the wall pass does, so every point's force is the
// one the force pass applies, to the bit. Nothing of the scene's state is
// written (the walls' touching bits go to a copy). Serial, in entry order
// and then particle order: the same records on any thread count.
#include <cstdint>
#include <vector>

#include "../kernels/rod_internal_loads.hpp"
#include "../kernels/rod_pair_pass.hpp"
#include "../kernels/rod_wall_pass.hpp"

namespace mixstress {

template <class T>
struct RodPointLoads {
  std::vector<std::int64_t> offset;    // per particle slot + 1: its loads are [offset[i], offset[i + 1])
  std::vector<RodPointLoad<T>> loads;  // by particle slot, in recording order
  // Scratch (kept to reuse its memory).
  std::vector<std::int32_t> raw_owner;
  std::vector<RodPointLoad<T>> raw;
  std::vector<std::uint64_t> wall_touching;
  RodLaneStorage<T, kRodRecordLaneReals> lanes;

  std::int64_t count(std::int64_t i) const { return offset[i + 1] - offset[i]; }
  const RodPointLoad<T>* of(std::int64_t i) const { return loads.data() + offset[i]; }
};

namespace detail {
template <class T>
MIXSTRESS_INLINE RodPointLoad<T> point_load(Vec3<T> force, Vec3<T> branch, Vec3<T> torque) {
  return {force, branch, torque - cross(branch, force)};
}

template <class Model, class T>
void record_pair_points(const RodPairArgs<T, Model>& a, std::int32_t entries, const RodLanes<T>& l, RodPointLoads<T>& out) {
  for (std::int32_t q0 = 0; q0 < entries; q0 += std::int32_t(kRodLaneChunk)) {
    const std::int32_t q1 = std::min<std::int32_t>(entries, q0 + std::int32_t(kRodLaneChunk));
    copy_to_rod_lanes(a.entries, q0, q1, l);
    evaluate_rod_lanes<Model, true>(l, q1 - q0, a.constants, a.tolerance, a.clock);
    for (std::int64_t k = 0; k < q1 - q0; ++k)
      for (int s = 0; s < 2; ++s) {
        if (!(l.touch(s)[k] > T(0))) continue;
        const Vec3<T> f = rod_lane_vec(l.slot_result(s, 0, 0), k);
        out.raw_owner.push_back(a.entries.owner[q0 + k]);
        out.raw.push_back(point_load(f, rod_lane_vec(l.slot_result(s, 3, 0), k), rod_lane_vec(l.slot_result(s, 1, 0), k)));
        out.raw_owner.push_back(a.entries.partner[q0 + k]);
        out.raw.push_back(point_load(-f, rod_lane_vec(l.slot_result(s, 4, 0), k), rod_lane_vec(l.slot_result(s, 2, 0), k)));
      }
  }
}
}  // namespace detail

// Records the point loads of particles [0, n): pairs from near entries
// [0, entries), then the walls. `walls.touching` is read, not written.
template <class Model, class T>
void record_rod_point_loads(const RodPairArgs<T, Model>& pairs, std::int32_t entries, RodWallArgs<T, Model> walls, std::int64_t n,
                            RodPointLoads<T>& out) {
  out.raw_owner.clear();
  out.raw.clear();
  const RodLanes<T> l = out.lanes.lanes();
  detail::record_pair_points(pairs, entries, l, out);
  out.wall_touching.assign(walls.touching, walls.touching + n);
  walls.touching = out.wall_touching.data();
  const RodWallLanes<T> wl = rod_wall_lanes(l);
  list_rod_wall_rounds(walls, 0, n, wl, [&](std::int64_t count) {
    evaluate_rod_wall_lanes<Model>(wl, count, walls.constants, walls.clock);
    for (std::int64_t k = 0; k < count; ++k) {
      out.raw_owner.push_back(wl.particle()[k]);
      out.raw.push_back(detail::point_load(rod_lane_vec(wl.f(), k), rod_lane_vec(wl.branch(), k), rod_lane_vec(wl.ti(), k)));
    }
  });
  // By particle, keeping the recording order (a counting sort).
  out.offset.assign(std::size_t(n) + 1, 0);
  for (std::int32_t i : out.raw_owner) ++out.offset[std::size_t(i) + 1];
  for (std::int64_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  out.loads.resize(out.raw.size());
  std::vector<std::int64_t>& next = out.offset;  // advanced while filling, then shifted back
  for (std::size_t k = 0; k < out.raw.size(); ++k) out.loads[next[out.raw_owner[k]]++] = out.raw[k];
  for (std::int64_t i = n; i > 0; --i) out.offset[i] = out.offset[i - 1];
  out.offset[0] = 0;
}

}  // namespace mixstress
