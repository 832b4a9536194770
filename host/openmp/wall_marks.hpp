#pragma once
// The walls near each particle (kernels/wall_forces.hpp near_walls_of), in
// a static schedule: each particle writes only its own mask.
#include <cstdint>
#include <vector>

#include "../../kernels/wall_forces.hpp"

namespace mixstress {

// With `among`, only the pieces marked there are tested. A rod (oriented
// store) by its bounding sphere, r + a: its centre's travel bounds the
// sphere's. The first `owned` particles (all: -1; the rest are images,
// which touch no wall).
template <class T>
void mark_near_walls(const ParticleStore<T>& store, const WallGroups<T>& groups, const RigidMotionZ<T>* motion, T skin,
                     std::vector<std::uint32_t>& near, const std::uint32_t* among = nullptr, std::int64_t owned = -1) {
  const std::int64_t n = owned >= 0 ? owned : static_cast<std::int64_t>(store.size());
  near.resize(n);
  const Vec3<T>* x = store.position.data();
  const T* r = store.radius.data();
  const T* half_length = store.oriented() ? store.half_length.data() : nullptr;
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    const T bound = half_length ? r[i] + half_length[i] : r[i];
    near[i] = near_walls_of(groups, motion, x[i], bound + skin, among ? among[i] : ~std::uint32_t(0));
  }
}

}  // namespace mixstress
