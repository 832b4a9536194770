#pragma once
// The particle-particle part of the contact stress sums
// (kernels/pair_forces.hpp add_pair_contact_stress_of), particle by particle
// in a static schedule: each particle writes only its own sum.
#include <cstdint>

#include "../../kernels/pair_forces.hpp"

namespace mixstress {

template <class T>
void add_pair_contact_stress(ParticleStore<T>& store, const NeighborList& nl, const NearList<T>& near, PairBuffers<T>& buffers,
                             Mat3<T>* stress, StressAlternatives<T>* alternatives, FaceBasis<T> basis) {
  const std::int64_t n = static_cast<std::int64_t>(store.size());
  const ParticleView<T> p = view(store);
  const PairView<T> buf = view(buffers);
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t i = 0; i < n; ++i) add_pair_contact_stress_of(p, buf, nl, near, stress, alternatives, basis, i);
}

}  // namespace mixstress
