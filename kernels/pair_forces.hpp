#pragma once
// Particle-particle forces: each pair is computed once by its owner, which
// sums its own share and writes the partner's share into a per-pair buffer;
// the gather pass then adds those shares in neighbour-list order. No atomics,
// and the summation order does not depend on the thread count.
#include <omp.h>

#include <cstdint>
#include <vector>

#include "parallel.hpp"
#include "contact_model.hpp"
#include "neighbor_list.hpp"
#include "particle_store.hpp"
#include "sphere_contact.hpp"

namespace mixstress {

template <class T>
struct PairBuffers {
  std::vector<Vec3<T>> force_j;     // per upper-row entry, N on the partner
  std::vector<Vec3<T>> torque_j;    // per upper-row entry, N m on the partner
  std::vector<Vec3<T>> tangential;  // per upper-row entry, m, contact history (see contact_history.hpp)
  std::vector<std::uint8_t> touching;  // per upper-row entry: in contact this step (else the rest is stale)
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

// Read-only view of the neighbour list's reverse rows, for the gather.
struct LowerView {
  const std::int32_t* __restrict offset;
  const std::int32_t* __restrict entry;
};
inline LowerView lower_view(const NeighborList& nl) { return {nl.lower_offset.data(), nl.lower.data()}; }

// Writes force and torque of every particle (overwrites: this is the first
// contribution of a step) and updates the pairs' history in place. Returns
// the number of touching pairs.
template <class Model, class T>
std::int64_t pair_forces(ParticleStore<T>& store, const NeighborList& nl, const PairTable<T>& table, PairBuffers<T>& buffers,
                         T dt) {
  const std::int64_t n = static_cast<std::int64_t>(store.size());
  if (buffers.force_j.size() < nl.upper.size()) {
    buffers.force_j.resize(nl.upper.size());
    buffers.torque_j.resize(nl.upper.size());
  }
  if (buffers.tangential.size() < nl.upper.size()) buffers.tangential.resize(nl.upper.size(), Vec3<T>{0, 0, 0});
  if (buffers.touching.size() < nl.upper.size()) buffers.touching.resize(nl.upper.size(), 0);
  const ParticleView<T> p = view(store);
  const PairView<T> buf = view(buffers);
  const std::int32_t* __restrict upper_offset = nl.upper_offset.data();
  const std::int32_t* __restrict upper = nl.upper.data();
  const PairConstants<T>* __restrict constants = table.constants.data();
  const int materials = table.materials;
  std::int64_t contacts = 0;
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles) reduction(+ : contacts)
  for (std::int64_t i = 0; i < n; ++i) {
    const Vec3<T> xi = p.position[i], vi = p.velocity[i], wi = p.angular_velocity[i];
    const T ri = p.radius[i], inv_mi = p.inv_mass[i], inv_ii = p.inv_inertia[i];
    const int mi = p.material[i];
    Vec3<T> fi{0, 0, 0}, ti{0, 0, 0};
    const std::int32_t end = upper_offset[i + 1];
    for (std::int32_t e = upper_offset[i]; e < end; ++e) {
      const std::int32_t j = upper[e];
      ContactGeometry<T> g;
      if (!sphere_sphere_contact(xi, ri, p.position[j], p.radius[j], g)) {
        // Only a contact that just ended has history to clear.
        if constexpr (Model::has_history)
          if (buf.touching[e]) buf.tangential[e] = {0, 0, 0};
        buf.touching[e] = 0;
        continue;
      }
      ++contacts;
      const T inv_mj = p.inv_mass[j], rj = p.radius[j];
      ContactKinematics<T> kin;
      kin.v_rel = (vi + cross(wi, g.branch_i)) - (p.velocity[j] + cross(p.angular_velocity[j], g.branch_j));
      kin.w_rel = wi - p.angular_velocity[j];
      kin.sqrt_m_eff = T(1) / std::sqrt(inv_mi + inv_mj);
      kin.r_eff = ri * rj / (ri + rj);
      kin.inv_inertia_sum = inv_ii + p.inv_inertia[j];
      Vec3<T> xi_t{0, 0, 0};
      if constexpr (Model::has_history) xi_t = buf.tangential[e];
      const ContactResult<T> r = Model::evaluate(constants[mi * materials + p.material[j]], g, kin, dt, xi_t);
      if constexpr (Model::has_history) buf.tangential[e] = xi_t;
      fi += r.force_i;
      ti += r.torque_i;
      buf.force_j[e] = -r.force_i;
      buf.torque_j[e] = r.torque_j;
      buf.touching[e] = 1;
    }
    p.force[i] = fi;
    p.torque[i] = ti;
  }
  return contacts;
}

// Adds the partners' shares written by pair_forces for particle i, in
// neighbour-list order.
template <class T>
MIXSTRESS_INLINE void gather_shares(const LowerView& nl, const PairView<T>& buf, std::int64_t i, Vec3<T>& f, Vec3<T>& t) {
  const std::int32_t end = nl.offset[i + 1];
  for (std::int32_t k = nl.offset[i]; k < end; ++k) {
    const std::int32_t e = nl.entry[k];
    if (!buf.touching[e]) continue;
    f += buf.force_j[e];
    t += buf.torque_j[e];
  }
}

// Adds the particle-particle part of each particle's contact stress sum
// sum_c f_c (x) l_c (f: force on the particle, l: centre to contact point), from
// the forces of the last evaluation. Diagnostic: run on sampling steps only.
template <class T>
void add_pair_contact_stress(ParticleStore<T>& store, const NeighborList& nl, PairBuffers<T>& buffers, Mat3<T>* stress) {
  const std::int64_t n = static_cast<std::int64_t>(store.size());
  const ParticleView<T> p = view(store);
  const PairView<T> buf = view(buffers);
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    Mat3<T> s = stress[i];
    for (std::int32_t e = nl.upper_offset[i]; e < nl.upper_offset[i + 1]; ++e) {
      if (!buf.touching[e]) continue;
      const std::int32_t j = nl.upper[e];
      const ContactGeometry<T> g = sphere_sphere_geometry(p.position[i], p.radius[i], p.position[j], p.radius[j]);
      add_outer(s, -buf.force_j[e], g.branch_i);
    }
    for (std::int32_t k = nl.lower_offset[i]; k < nl.lower_offset[i + 1]; ++k) {
      const std::int32_t e = nl.lower[k];
      if (!buf.touching[e]) continue;
      const std::int32_t o = nl.owner[e];
      const ContactGeometry<T> g = sphere_sphere_geometry(p.position[o], p.radius[o], p.position[i], p.radius[i]);
      add_outer(s, buf.force_j[e], g.branch_j);
    }
    stress[i] = s;
  }
}

}  // namespace mixstress
