#pragma once
// Per-pair data of the neighbour list: the partner's share of each contact,
// the tangential history and the touching flag. Indexed by the entries of
// NeighborList (upper rows) or by its lower slots (see lower_slot).
#include <cstdint>
#include <vector>

#include "contact_lanes.hpp"
#include "neighbor_list.hpp"
#include "vec3.hpp"

namespace mixstress {

template <class T>
struct PairBuffers {
  std::vector<Vec3<T>> force_j;     // per lower slot, N on the partner (0 unless touching, for near entries)
  std::vector<Vec3<T>> torque_j;    // per lower slot, N m on the partner
  std::vector<Vec3<T>> tangential;  // per upper entry, m, contact history (see contact_history.hpp)
  std::vector<std::uint8_t> touching;  // per upper entry: in contact at the last evaluation
  std::vector<LaneStorage<T>> lanes;   // per thread, the listed contacts of a block

  // Sizes the buffers for a freshly built list (new entries: no history, not
  // touching). Called once after each neighbour build, before the history is
  // restored and zero_idle_shares (near_list.hpp) zeroes the idle shares.
  void fit(const NeighborList& nl) {
    const std::size_t m = nl.upper.size();
    force_j.resize(m);
    torque_j.resize(m);
    tangential.resize(m, Vec3<T>{0, 0, 0});
    touching.resize(m, 0);
  }
};

template <class T>
struct PairView {
  Vec3<T>* __restrict force_j;
  Vec3<T>* __restrict torque_j;
  Vec3<T>* __restrict tangential;
  std::uint8_t* __restrict touching;
};
template <class T>
PairView<T> view(PairBuffers<T>& b) {
  return {b.force_j.data(), b.torque_j.data(), b.tangential.data(), b.touching.data()};
}

}  // namespace mixstress
