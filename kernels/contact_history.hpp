#pragma once
// Per-particle contact history in fixed slots keyed by the partner's
// persistent id (GPU style: no maps, no pointers). Only the pair's owner (the
// member with the smaller id) keeps the entry. The slots of a particle are
// compacted every step: entries of pairs no longer in contact disappear.
#include <cstdint>
#include <vector>

#include "vec3.hpp"

namespace mixstress {

template <class T>
struct ContactHistory {
  int slots = 12;                     // per particle; overflow is an error
  std::vector<std::int32_t> count;    // n
  std::vector<std::int32_t> partner;  // n x slots, persistent id of the partner
  std::vector<Vec3<T>> tangential;    // n x slots, m, tangential spring displacement

  void resize(std::size_t n) {
    count.resize(n, 0);
    partner.resize(n * slots, -1);
    tangential.resize(n * slots, Vec3<T>{0, 0, 0});
  }
  void clear() {
    std::fill(count.begin(), count.end(), 0);
  }
};

// History of contacts with walls: one tangential displacement per particle
// and wall piece, zero when not in contact (a new contact starts from zero).
template <class T>
struct WallHistory {
  std::vector<Vec3<T>> tangential;  // n, m
};

}  // namespace mixstress
