#pragma once
// The walls near each particle (kernels/wall_forces.hpp near_walls_of), in
// a static schedule: each particle writes only its own mask.
#include <cstdint>
#include <vector>

#include "../../kernels/wall_forces.hpp"

namespace mixstress {

// With `among`, only the pieces marked there are tested.
template <class T>
void mark_near_walls(const ParticleStore<T>& store, const WallGroups<T>& groups, const RigidMotionZ<T>* motion, T skin,
                     std::vector<std::uint32_t>& near, const std::uint32_t* among = nullptr) {
  const std::int64_t n = static_cast<std::int64_t>(store.size());
  near.resize(n);
  const Vec3<T>* x = store.position.data();
  const T* r = store.radius.data();
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t i = 0; i < n; ++i) near[i] = near_walls_of(groups, motion, x[i], r[i] + skin, among ? among[i] : ~std::uint32_t(0));
}

}  // namespace mixstress
