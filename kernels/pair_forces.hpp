#pragma once
// Particle-particle forces: each pair is computed once by its owner, which
// sums its own share and writes the partner's share into a per-pair buffer;
// the gather pass then adds those shares in neighbour-list order. No atomics,
// and the summation order does not depend on the thread count.
#include <omp.h>

#include <cstdint>
#include <vector>

#include "contact_history.hpp"
#include "contact_model.hpp"
#include "neighbor_list.hpp"
#include "particle_store.hpp"
#include "sphere_contact.hpp"

namespace mixstress {

template <class T>
struct PairBuffers {
  std::vector<Vec3<T>> force_j;   // per upper-row entry, N on the partner
  std::vector<Vec3<T>> torque_j;  // per upper-row entry, N m on the partner
};

struct PairLoopStatus {
  std::int64_t contacts = 0;
  std::int64_t overflow_slot = -1;  // smallest slot whose history overflowed, or -1
};

// Writes force and torque of every particle (overwrites: this is the first
// contribution of a step). With history, the next history is written to the
// `next_` arrays and swapped in at the end.
template <class Model, class T>
PairLoopStatus pair_forces(ParticleStore<T>& p, const NeighborList& nl, ContactHistory<T>& hist,
                           const PairTable<T>& table, PairBuffers<T>& buf, T dt) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const int S = hist.slots;
  if (buf.force_j.size() < nl.upper.size()) {
    buf.force_j.resize(nl.upper.size());
    buf.torque_j.resize(nl.upper.size());
  }
  std::int64_t contacts = 0;
  std::int64_t overflow = n;
#pragma omp parallel for schedule(static) reduction(+ : contacts) reduction(min : overflow)
  for (std::int64_t i = 0; i < n; ++i) {
    const Vec3<T> xi = p.position[i], vi = p.velocity[i], wi = p.angular_velocity[i];
    const T ri = p.radius[i], inv_mi = p.inv_mass[i], inv_ii = p.inv_inertia[i];
    const int mi = p.material[i];
    Vec3<T> fi{0, 0, 0}, ti{0, 0, 0};
    int old_count = 0, new_count = 0;
    const std::int32_t* old_partner = nullptr;
    const Vec3<T>* old_xi = nullptr;
    std::int32_t* new_partner = nullptr;
    Vec3<T>* new_xi = nullptr;
    if constexpr (Model::has_history) {
      old_count = hist.count[i];
      old_partner = hist.partner.data() + std::size_t(i) * S;
      old_xi = hist.tangential.data() + std::size_t(i) * S;
      new_partner = hist.next_partner.data() + std::size_t(i) * S;
      new_xi = hist.next_tangential.data() + std::size_t(i) * S;
    }
    const std::int32_t end = nl.upper_offset[i + 1];
    for (std::int32_t e = nl.upper_offset[i]; e < end; ++e) {
      const std::int32_t j = nl.upper[e];
      ContactGeometry<T> g;
      if (!sphere_sphere_contact(xi, ri, p.position[j], p.radius[j], g)) {
        buf.force_j[e] = {0, 0, 0};
        buf.torque_j[e] = {0, 0, 0};
        continue;
      }
      ++contacts;
      const T inv_mj = p.inv_mass[j], rj = p.radius[j];
      ContactKinematics<T> kin;
      kin.v_rel = (vi + cross(wi, g.branch_i)) - (p.velocity[j] + cross(p.angular_velocity[j], g.branch_j));
      kin.w_rel = wi - p.angular_velocity[j];
      kin.m_eff = T(1) / (inv_mi + inv_mj);
      kin.r_eff = ri * rj / (ri + rj);
      kin.inv_inertia_sum = inv_ii + p.inv_inertia[j];
      Vec3<T> xi_t{0, 0, 0};
      if constexpr (Model::has_history) {
        const std::int32_t idj = p.id[j];
        for (int s = 0; s < old_count; ++s)
          if (old_partner[s] == idj) { xi_t = old_xi[s]; break; }
      }
      const ContactResult<T> r = Model::evaluate(table(mi, p.material[j]), g, kin, dt, xi_t);
      fi += r.force_i;
      ti += r.torque_i;
      buf.force_j[e] = -r.force_i;
      buf.torque_j[e] = r.torque_j;
      if constexpr (Model::has_history) {
        if (new_count < S) {
          new_partner[new_count] = p.id[j];
          new_xi[new_count] = xi_t;
        } else if (i < overflow) {
          overflow = i;
        }
        ++new_count;
      }
    }
    if constexpr (Model::has_history) hist.next_count[i] = new_count < S ? new_count : S;
    p.force[i] = fi;
    p.torque[i] = ti;
  }
  if constexpr (Model::has_history) hist.swap_next();
  PairLoopStatus st;
  st.contacts = contacts;
  st.overflow_slot = overflow < n ? overflow : -1;
  return st;
}

// Adds the partners' shares written by pair_forces.
template <class T>
void gather_pair_forces(ParticleStore<T>& p, const NeighborList& nl, const PairBuffers<T>& buf) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3<T> f = p.force[i], t = p.torque[i];
    const std::int32_t end = nl.lower_offset[i + 1];
    for (std::int32_t k = nl.lower_offset[i]; k < end; ++k) {
      f += buf.force_j[nl.lower[k]];
      t += buf.torque_j[nl.lower[k]];
    }
    p.force[i] = f;
    p.torque[i] = t;
  }
}

}  // namespace mixstress
