#pragma once
// Particle-particle forces: each pair is computed once by its owner, which
// sums its own share and writes the partner's share into a per-pair buffer;
// the gather pass then adds those shares in neighbour-list order. No atomics,
// and the summation order does not depend on the thread count.
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "parallel.hpp"
#include "contact_lanes.hpp"
#include "contact_model.hpp"
#include "neighbor_list.hpp"
#include "particle_store.hpp"
#include "sphere_contact.hpp"

namespace mixstress {

template <class T>
struct PairBuffers {
  std::vector<Vec3<T>> force_j;     // per lower-row entry (see NeighborList::lower_slot), N on the partner
  std::vector<Vec3<T>> torque_j;    // per lower-row entry, N m on the partner
  std::vector<Vec3<T>> tangential;  // per upper-row entry, m, contact history (see contact_history.hpp)
  std::vector<std::uint8_t> touching;  // per upper-row entry: in contact this step (else the rest is stale)
  std::vector<LaneStorage<T>> lanes;   // per thread, the listed contacts of a block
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

inline constexpr std::int64_t kPairBlock = 64;  // particles listed into the lanes at a time

// Writes force and torque of every particle (overwrites: this is the first
// contribution of a step) and updates the pairs' history in place. Returns
// the number of touching pairs. Per block of particles: (1) test the
// candidate pairs and list the touching ones into the thread's lanes (1a-c),
// (2) evaluate the contact law over the lanes (vectorised,
// contact_lanes.hpp), (3) write the partners' shares and sum each particle's
// own, in neighbour-list order, so the sums do not depend on the thread count.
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
  const std::int32_t* __restrict upper_offset = nl.upper_offset.data();
  const std::int64_t blocks = (n + kPairBlock - 1) / kPairBlock;
  std::int64_t widest = 0;  // most candidates of any block: the lanes' size
  for (std::int64_t b = 0; b < blocks; ++b)
    widest = std::max<std::int64_t>(widest, upper_offset[std::min(n, (b + 1) * kPairBlock)] - upper_offset[b * kPairBlock]);
  const bool parallel = n >= kParallelMinParticles;
  buffers.lanes.resize(std::size_t(parallel ? omp_get_max_threads() : 1));
  for (auto& l : buffers.lanes) l.reserve(widest);

  const ParticleView<T> shared_p = view(store);
  const PairView<T> shared_buf = view(buffers);
  const std::int32_t* shared_upper = nl.upper.data();
  const std::int32_t* shared_lower_slot = nl.lower_slot.data();
  const std::int32_t* shared_owner = nl.owner.data();
  const PairConstants<T>* __restrict constants = table.constants.data();
  const int materials = table.materials;
  LaneStorage<T>* storage = buffers.lanes.data();
  std::int64_t contacts = 0;
#pragma omp parallel for schedule(static) if (parallel) reduction(+ : contacts)
  for (std::int64_t b = 0; b < blocks; ++b) {
    // Private copies of the views: the lanes' stores could otherwise alias
    // the shared ones, and every pointer would be reloaded per pair.
    const ParticleView<T> p = shared_p;
    const PairView<T> buf = shared_buf;
    const std::int32_t* __restrict upper = shared_upper;
    const std::int32_t* __restrict lower_slot = shared_lower_slot;
    const std::int32_t* __restrict owner = shared_owner;
    const ContactLanes<T> l = storage[parallel ? omp_get_thread_num() : 0].lanes();
    const std::int64_t first = b * kPairBlock, last = std::min(n, first + kPairBlock);
    // (1a) Which candidates touch, over the block's entries as one flat loop
    // (vectorised with gathers), then (1b) the touching ones listed. The list
    // is built branch-free: the outcome is close to a coin toss, so a branch
    // would mispredict; every entry is written and only a touching one
    // advances the list.
    const std::int32_t e_first = upper_offset[first], e_last = upper_offset[last];
    std::uint8_t* __restrict touch = l.touch;
#pragma GCC ivdep
    for (std::int32_t e = e_first; e < e_last; ++e) {
      const std::int32_t i = owner[e], j = upper[e];
      const T rsum = p.radius[i] + p.radius[j];
      touch[e - e_first] = norm2(p.position[i] - p.position[j]) < rsum * rsum;
    }
    std::int64_t count = 0;
    for (std::int32_t e = e_first; e < e_last; ++e) {
      const std::uint8_t t = touch[e - e_first];
      // Only a contact that just ended has history to clear.
      if constexpr (Model::has_history)
        if (buf.touching[e] > t) buf.tangential[e] = {0, 0, 0};
      buf.touching[e] = t;
      l.entry[count] = e;
      l.owner[count] = owner[e];
      count += t;
    }
    // (1c) The touching pairs' data into the lanes.
    for (std::int64_t k = 0; k < count; ++k) {
      const std::int32_t e = l.entry[k];
      const std::int64_t i = l.owner[k];
      const std::int32_t j = upper[e];
      const Vec3<T> d = p.position[i] - p.position[j];
      const Vec3<T> dv = p.velocity[i] - p.velocity[j], wi = p.angular_velocity[i], wj = p.angular_velocity[j];
      Vec3<T> h{0, 0, 0};
      if constexpr (Model::has_history) h = buf.tangential[e];
      l.dx[k] = d.x; l.dy[k] = d.y; l.dz[k] = d.z;
      l.r_i[k] = p.radius[i]; l.r_j[k] = p.radius[j];
      l.inv_mass_sum[k] = p.inv_mass[i] + p.inv_mass[j];
      l.inv_inertia_sum[k] = p.inv_inertia[i] + p.inv_inertia[j];
      l.vx[k] = dv.x; l.vy[k] = dv.y; l.vz[k] = dv.z;
      l.wix[k] = wi.x; l.wiy[k] = wi.y; l.wiz[k] = wi.z;
      l.wjx[k] = wj.x; l.wjy[k] = wj.y; l.wjz[k] = wj.z;
      l.hx[k] = h.x; l.hy[k] = h.y; l.hz[k] = h.z;
      l.pair_constants[k] = p.material[i] * materials + p.material[j];
    }
    evaluate_lanes<Model>(l, count, constants, dt);
    contacts += count;
    std::int64_t k = 0;
    for (std::int64_t i = first; i < last; ++i) {
      Vec3<T> fi{0, 0, 0}, ti{0, 0, 0};
      for (; k < count && l.owner[k] == i; ++k) {
        const std::int32_t e = l.entry[k];
        const Vec3<T> f{l.fx[k], l.fy[k], l.fz[k]};
        fi += f;
        ti += Vec3<T>{l.tix[k], l.tiy[k], l.tiz[k]};
        const std::int32_t s = lower_slot[e];
        buf.force_j[s] = -f;
        buf.torque_j[s] = {l.tjx[k], l.tjy[k], l.tjz[k]};
        if constexpr (Model::has_history) buf.tangential[e] = {l.hx[k], l.hy[k], l.hz[k]};
      }
      p.force[i] = fi;
      p.torque[i] = ti;
    }
  }
  return contacts;
}

// Adds the partners' shares written by pair_forces for particle i, in
// neighbour-list order.
template <class T>
MIXSTRESS_INLINE void gather_shares(const LowerView& nl, const PairView<T>& buf, std::int64_t i, Vec3<T>& f, Vec3<T>& t) {
  const std::int32_t end = nl.offset[i + 1];
  // A select, not a branch: whether a candidate touches is close to a coin
  // toss. Stale shares of non-touching entries are finite and multiplied out.
  for (std::int32_t k = nl.offset[i]; k < end; ++k) {
    const T touch = T(buf.touching[nl.entry[k]]);  // 0 or 1
    f += touch * buf.force_j[k];
    t += touch * buf.torque_j[k];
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
      add_outer(s, -buf.force_j[nl.lower_slot[e]], g.branch_i);
    }
    for (std::int32_t k = nl.lower_offset[i]; k < nl.lower_offset[i + 1]; ++k) {
      const std::int32_t e = nl.lower[k];
      if (!buf.touching[e]) continue;
      const std::int32_t o = nl.owner[e];
      const ContactGeometry<T> g = sphere_sphere_geometry(p.position[o], p.radius[o], p.position[i], p.radius[i]);
      add_outer(s, buf.force_j[k], g.branch_j);
    }
    stress[i] = s;
  }
}

}  // namespace mixstress
