#pragma once
// Random particles and near entries as a near list holds them, for the
// lane-move tests
// (test_pair_lane_io, test_rod_lanes). Near entries: owners ascending, each partner above
// its owner, the last entry's partner the last particle (so a 4-wide read
// at the arrays' end is exercised), the share slots a permutation.
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

#include "../kernels/particle_store.hpp"

namespace mixstress {

// A particle of random state around a 3 mm sphere (0.1 m box, 1 m/s,
// 100 rad/s, three materials).
inline ParticleStore<double>::Record random_particle(std::mt19937& g) {
  std::uniform_real_distribution<double> u(-1, 1);
  return {.position = {0.05 * u(g), 0.05 * u(g), 0.05 * u(g)},
          .velocity = {u(g), u(g), u(g)},
          .angular_velocity = {100 * u(g), 100 * u(g), 100 * u(g)},
          .radius = 0.0015 * (1.2 + u(g)),
          .inv_mass = 1e4 * (1.5 + u(g)),
          .inv_inertia = 1e9 * (1.5 + u(g)),
          .material = std::int32_t(g() % 3)};
}

inline void random_near_entries(int n, int entries, std::mt19937& g, std::vector<std::int32_t>& owner, std::vector<std::int32_t>& partner,
                                std::vector<std::int32_t>& share) {
  for (int q = 0; q < entries; ++q) {
    const std::int32_t i = std::int32_t(q * (n - 1) / entries);
    owner.push_back(i);
    partner.push_back(q == entries - 1 ? n - 1 : i + 1 + std::int32_t(g() % std::uint32_t(n - 1 - i)));
  }
  share.resize(entries);
  std::iota(share.begin(), share.end(), 0);
  std::shuffle(share.begin(), share.end(), g);
}

}  // namespace mixstress
