#pragma once
// Per-pair data. The tangential history and the touching flag live per
// entry of NeighborList (upper rows) across near builds, and per near entry
// while a near list lasts (what the pair pass reads and writes: its entries
// in order, no gather through the neighbour list); NearList::build copies
// them in and NearList::put_back out. The partner's share of each contact is
// indexed by the partner slots of the near list (NearList::share); a slot's
// share is read only where share_touching is set (the gather adds the
// touching slots only), so nothing else of it needs to be zero.
//
// A pair may touch at up to `points` places at once (two for rods lying
// side by side; one for spheres): the history and touching flags are kept
// per contact point, at entry * points + k for point k of an entry, so a
// point keeps its own tangential spring. The partner's share (force_j,
// torque_j) is the sum over a pair's points and stays per partner slot;
// share_touching is set when any point of the pair touches.
#include <cstdint>
#include <type_traits>
#include <vector>

#include "contact_lanes.hpp"
#include "neighbor_list.hpp"
#include "vec3.hpp"

namespace mixstress {

template <class T>
struct PairBuffers {
  int points = 1;                            // contact points per pair (history and touching per point)
  std::vector<Vec3<T>> force_j;              // per near partner slot, N on the partner (valid where share_touching)
  std::vector<Vec3<T>> torque_j;             // per near partner slot, N m on the partner (sized by NearList::build)
  std::vector<std::uint8_t> share_touching;  // per near partner slot: its pair touched at the last evaluation
  std::vector<Vec3<T>> tangential;           // per upper entry and point, m, contact history (see contact_history.hpp)
  std::vector<std::uint8_t> touching;        // per upper entry and point: in contact at the last evaluation
  std::vector<Vec3<T>> near_tangential;      // per near entry and point, the same while the near list lasts
  std::vector<std::uint8_t> near_touching;   // per near entry and point
  std::vector<LaneStorage<T>> lanes;         // per thread, the listed contacts of a block

  // Sizes the per-entry buffers for a freshly built list (new entries: no
  // history, not touching). Called once after each neighbour build, before
  // the history is restored and the near list built.
  void fit(const NeighborList& nl) {
    const std::size_t m = nl.upper.size() * std::size_t(points);
    tangential.resize(m, Vec3<T>{0, 0, 0});
    touching.resize(m, 0);
  }
};

template <class T>
struct PairView {
  Vec3<T>* __restrict force_j;
  Vec3<T>* __restrict torque_j;
  Vec3<T>* __restrict tangential;           // per near entry and point
  std::uint8_t* __restrict touching;        // per near entry and point
  std::uint8_t* __restrict share_touching;  // per near partner slot
};
template <class T>
PairView<T> view(PairBuffers<T>& b) {
  return {b.force_j.data(), b.torque_j.data(), b.near_tangential.data(), b.near_touching.data(), b.share_touching.data()};
}

// Calls f with the point count as a compile-time constant (1 or 2), so the
// per-point copies of the list builds compile to the loops of one point for
// spheres.
template <class F>
MIXSTRESS_INLINE decltype(auto) with_points(int points, F&& f) {
  if (points == 2) return f(std::integral_constant<int, 2>{});
  return f(std::integral_constant<int, 1>{});
}

}  // namespace mixstress
