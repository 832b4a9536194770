#pragma once
// The rods' pair pass (RodSimulation, host/rod_simulation.hpp): for the near
// entries of the owner particles [i0, i1), in rounds of lanes
// (kernels/rod_lanes.hpp), the capsule pair's up to two points
// (capsule_capsule's rule), the model at each touching point, scaled by the
// point's weight, summed into the owner's force and torque and into the
// partner's share slot (NearList::share; the gather adds it, finish_gather
// of kernels/finish_pass.hpp). Pure: each entry's law depends on that entry
// only and the sums run in entry order, so any split of the particles or
// the rounds gives the same bits.
//
// Effective mass: the translational m* = m_i m_j / (m_i + m_j), shared by
// the touching points in proportion to their weights, m*_k = m* / sum_k w_k
// (the damper of each point then scales with sqrt(m*_k)): a rod dropped
// flat on another, or on a plane, whose two points of weight 1 act as one
// contact of twice the stiffness on m*, rebounds with the model's
// restitution (with m* at each point, its damping ratio would be sqrt(2)
// times the model's). One point of weight 1 is the sphere's m*.
//
// The two-point mode capsule_capsule passes back is not stored: a pair was
// in it when both its slots touched at the last evaluation (the touching
// flags, carried across rebuilds with the history). A pair in the regime
// whose far end has lifted is then tested against the entering tolerance
// again (and leaves the regime below the leaving one): its one touching
// point keeps its slot either way.
#include <algorithm>
#include <cstdint>

#include "capsule_geometry.hpp"
#include "contact_params.hpp"
#include "pair_buffers.hpp"
#include "particle_store.hpp"
#include "rod_lanes.hpp"

namespace mixstress {

template <class T, class Model>
struct RodPairArgs {
  ParticleView<T> p;
  PairView<T> buf;                   // history and touching at near entry * 2 + point
  const std::int32_t* upper_offset;  // NearList: per owner + 1
  const std::int32_t* owner;         // per near entry
  const std::int32_t* partner;       // per near entry
  const std::int32_t* share;         // per near entry: its partner slot
  const typename Model::template Constants<T>* constants;
  int materials;
  ParallelTolerance<T> tolerance;
  ContactClock<T> clock;
};

struct RodPairSums {
  std::int64_t contacts = 0;     // touching points
  double largest_overlap_m = 0;  // of any point
};

// Near entries [q_first, q_last) into lanes 0, 1, ...
template <class T, class Model>
MIXSTRESS_INLINE void copy_to_rod_lanes(const RodPairArgs<T, Model>& a, std::int32_t q_first, std::int32_t q_last,
                                        const RodLanes<T>& lanes) {
  const ParticleView<T> p = a.p;
  const PairView<T> buf = a.buf;
  const RodLanes<T> l = lanes;
  for (std::int32_t q = q_first; q < q_last; ++q) {
    const std::int64_t k = q - q_first;
    const std::int32_t i = a.owner[q], j = a.partner[q];
    const Vec3<T> w0 = p.position[i] - p.position[j], dv = p.velocity[i] - p.velocity[j];
    store_rod_lane_vec(l.wx(), k, w0);
    const Quat<T> qi = p.orientation[i], qj = p.orientation[j];
    const T qiv[4] = {qi.w, qi.x, qi.y, qi.z}, qjv[4] = {qj.w, qj.x, qj.y, qj.z};
    for (int c = 0; c < 4; ++c) {
      l.qi(c)[k] = qiv[c];
      l.qj(c)[k] = qjv[c];
    }
    l.a_i()[k] = p.half_length[i];
    l.a_j()[k] = p.half_length[j];
    l.r_i()[k] = p.radius[i];
    l.r_j()[k] = p.radius[j];
    l.inv_mass_sum()[k] = p.inv_mass[i] + p.inv_mass[j];
    l.inv_inertia_sum()[k] = p.inv_inertia[i] + p.inv_inertia[j];
    store_rod_lane_vec(l.dv(0), k, dv);
    store_rod_lane_vec(l.w_i(0), k, p.angular_velocity[i]);
    store_rod_lane_vec(l.w_j(0), k, p.angular_velocity[j]);
    for (int s = 0; s < 2; ++s) {
      store_rod_lane_vec(l.h(s, 0), k, buf.tangential[std::int64_t(q) * 2 + s]);
      l.was(s)[k] = buf.touching[std::int64_t(q) * 2 + s] != 0 ? T(1) : T(0);
    }
    l.pair_constants()[k] = p.material[i] * a.materials + p.material[j];
  }
}

// The lanes' results of entries [q_first, q_last), in entry order: added
// to the owner's force and torque, the partner's share and the points'
// springs and touching flags stored.
template <class T, class Model>
MIXSTRESS_INLINE void write_rod_shares(const RodPairArgs<T, Model>& a, std::int32_t q_first, std::int32_t q_last, const RodLanes<T>& lanes,
                                       RodPairSums& sums) {
  const ParticleView<T> p = a.p;
  const PairView<T> buf = a.buf;
  const RodLanes<T> l = lanes;
  for (std::int32_t q = q_first; q < q_last; ++q) {
    const std::int64_t k = q - q_first;
    const std::int32_t i = a.owner[q], s = a.share[q];
    const Vec3<T> f = rod_lane_vec(l.f(0), k);
    p.force[i] += f;
    p.torque[i] += rod_lane_vec(l.t_i(0), k);
    buf.force_j[s] = -f;
    buf.torque_j[s] = rod_lane_vec(l.t_j(0), k);
    std::uint8_t any = 0;
    for (int c = 0; c < 2; ++c) {
      const std::uint8_t t = l.touch(c)[k] > T(0) ? 1 : 0;
      buf.touching[std::int64_t(q) * 2 + c] = t;
      buf.tangential[std::int64_t(q) * 2 + c] = rod_lane_vec(l.h(c, 0), k);
      sums.contacts += t;
      any |= t;
    }
    buf.share_touching[s] = any;
    sums.largest_overlap_m = std::max(sums.largest_overlap_m, double(l.overlap()[k]));
  }
}

// Owner sums into force and torque of [i0, i1) (set, not added: the pass
// opens a force evaluation).
template <class Model, class T>
RodPairSums rod_pair_range(const RodPairArgs<T, Model>& a, std::int64_t i0, std::int64_t i1, const RodLanes<T>& lanes) {
  std::fill(a.p.force + i0, a.p.force + i1, Vec3<T>{0, 0, 0});
  std::fill(a.p.torque + i0, a.p.torque + i1, Vec3<T>{0, 0, 0});
  RodPairSums sums;
  const std::int32_t q_end = a.upper_offset[i1];
  for (std::int32_t q_first = a.upper_offset[i0]; q_first < q_end; q_first += std::int32_t(kRodLaneChunk)) {
    const std::int32_t q_last = std::min<std::int32_t>(q_end, q_first + std::int32_t(kRodLaneChunk));
    copy_to_rod_lanes(a, q_first, q_last, lanes);
    evaluate_rod_lanes<Model>(lanes, q_last - q_first, a.constants, a.tolerance, a.clock);
    write_rod_shares(a, q_first, q_last, lanes, sums);
  }
  return sums;
}

}  // namespace mixstress
