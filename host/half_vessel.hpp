#pragma once
// What a simulation keeps of a periodic half vessel (host/half_turn.hpp)
// and the steps it adds to the engine's (host/simulation.hpp): the images
// appended around whatever reads the lists, and at each neighbour build the
// particles that crossed the seam turned back with their springs.
#include <cstdint>
#include <utility>
#include <vector>

#include "../kernels/particle_store.hpp"
#include "half_turn.hpp"

namespace mixstress {

template <class T>
struct HalfVessel {
  bool on = false;
  HalfTurnPeriodic request;
  HalfTurnImages<T> images;
  std::int64_t crossings = 0;  // particles turned back into the half so far

  // f() with the images appended after the particles (their motion that
  // of the particles now), dropped again after it; f() alone without a
  // half vessel.
  template <class F>
  void with_images(ParticleStore<T>& p, F&& f) const {
    if (!on) {
      f();
      return;
    }
    const std::size_t n = p.size();
    images.append(p, n);
    try {
      f();
    } catch (...) {
      HalfTurnImages<T>::drop(p, n);
      throw;
    }
    HalfTurnImages<T>::drop(p, n);
  }

  // The history stashed with the last build's images (their ids are the
  // keys); the particles that have crossed the seam turned back into the
  // half, their springs with them (a pair spring with a crossing particle
  // copied to the partner first: across the seam each of the two computes
  // the pair).
  template <class Lists, class Walls>
  void stash_and_turn(ParticleStore<T>& p, Lists& lists, Walls& walls) {
    with_images(p, [&] { lists.stash_pair_history(p); });
    const std::vector<std::uint8_t> crossing = images.crossing(p);
    lists.mirror_history_of_crossing(p, crossing);
    for (std::size_t i = 0; i < crossing.size(); ++i) {
      if (!crossing[i]) continue;
      HalfTurnImages<T>::turn(p, i);
      lists.turn_history_half(std::int64_t(i));
      walls.turn_rows_half(std::int64_t(i), images.piece_image());
      ++crossings;
    }
  }

  // The particles within `reach_m` of the seam in `position` get images
  // (reach: the largest pair reach, 2 r_max + skin); their cells for the
  // lists, whose images start after `owned` particles.
  ImageCells choose(const std::vector<Vec3<T>>& position, const CellGrid<T>& grid, T reach_m, const std::vector<std::int32_t>& id,
                    std::size_t owned) {
    images.choose(position, grid, reach_m, reach_m, id);
    return {&images.cells(), static_cast<std::int64_t>(owned)};
  }
};

}  // namespace mixstress
