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
#include "rod_lane_io.hpp"
#include "rod_lanes.hpp"

namespace mixstress {

template <class T, class Model>
struct RodPairArgs {
  RodLaneSource<T> entries;          // particles, pair buffers, near entries' owner, partner, share
  const std::int32_t* upper_offset;  // NearList: per owner + 1
  const typename Model::template Constants<T>* constants;
  ParallelTolerance<T> tolerance;
  ContactClock<T> clock;
};

// Owner sums into force and torque of [i0, i1) (set, not added: the pass
// opens a force evaluation).
template <class Model, class T>
RodPairSums rod_pair_range(const RodPairArgs<T, Model>& a, std::int64_t i0, std::int64_t i1, const RodLanes<T>& lanes) {
  std::fill(a.entries.p.force + i0, a.entries.p.force + i1, Vec3<T>{0, 0, 0});
  std::fill(a.entries.p.torque + i0, a.entries.p.torque + i1, Vec3<T>{0, 0, 0});
  RodPairSums sums;
  const std::int32_t q_end = a.upper_offset[i1];
  for (std::int32_t q_first = a.upper_offset[i0]; q_first < q_end; q_first += std::int32_t(kRodLaneChunk)) {
    const std::int32_t q_last = std::min<std::int32_t>(q_end, q_first + std::int32_t(kRodLaneChunk));
    copy_to_rod_lanes(a.entries, q_first, q_last, lanes);
    evaluate_rod_lanes<Model>(lanes, q_last - q_first, a.constants, a.tolerance, a.clock);
    write_rod_shares(a.entries, q_first, q_last, lanes, sums);
  }
  return sums;
}

}  // namespace mixstress
