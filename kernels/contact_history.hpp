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
  // The pair loop reads the history above and writes the next step's into
  // these, then the two are swapped (no copy, no in-place hazards).
  std::vector<std::int32_t> next_count, next_partner;
  std::vector<Vec3<T>> next_tangential;

  void resize(std::size_t n) {
    count.resize(n, 0);
    partner.resize(n * slots, -1);
    tangential.resize(n * slots, Vec3<T>{0, 0, 0});
    next_count.resize(n, 0);
    next_partner.resize(n * slots, -1);
    next_tangential.resize(n * slots, Vec3<T>{0, 0, 0});
  }
  void swap_next() {
    count.swap(next_count);
    partner.swap(next_partner);
    tangential.swap(next_tangential);
  }
};

}  // namespace mixstress
