#pragma once
// The rods' pair pass (RodSimulation, host/rod_simulation.hpp): for the near
// entries of the owner particles [i0, i1), the capsule pair's up to two
// points (capsule_capsule), the model at each touching point, scaled by the
// point's weight, summed into the owner's force and torque and into the
// partner's share slot (NearList::share; the gather adds it, finish_gather
// of kernels/finish_pass.hpp). Pure: each range writes only its owners, its
// entries and their share slots, so any split gives the same bits.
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
#include "rigid_rotation.hpp"
#include "rod_contact.hpp"

namespace mixstress {

template <class T, class Model>
struct RodPairArgs {
  ParticleView<T> p;
  PairView<T> buf;                   // history and touching at near entry * 2 + point
  const std::int32_t* upper_offset;  // NearList: per owner + 1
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

// Owner sums into force and torque of [i0, i1) (set, not added: the pass
// opens a force evaluation).
template <class Model, class T>
RodPairSums rod_pair_range(const RodPairArgs<T, Model>& a, std::int64_t i0, std::int64_t i1) {
  const ParticleView<T> p = a.p;
  const PairView<T> buf = a.buf;
  RodPairSums sums;
  for (std::int64_t i = i0; i < i1; ++i) {
    const Vec3<T> xi = p.position[i], ei = body_axis(p.orientation[i]), vi = p.velocity[i], wi = p.angular_velocity[i];
    const T ai = p.half_length[i], ri = p.radius[i];
    Vec3<T> f_sum{0, 0, 0}, t_sum{0, 0, 0};
    for (std::int32_t q = a.upper_offset[i]; q < a.upper_offset[i + 1]; ++q) {
      const std::int32_t j = a.partner[q];
      const Vec3<T> xj = p.position[j], ej = body_axis(p.orientation[j]);
      const T aj = p.half_length[j], rj = p.radius[j];
      std::uint8_t* touching = buf.touching + std::int64_t(q) * 2;
      Vec3<T>* stored = buf.tangential + std::int64_t(q) * 2;
      const bool was[2] = {touching[0] != 0, touching[1] != 0};
      const CapsuleContacts<T> c = capsule_capsule(xi, ei, ai, ri, xj, ej, aj, rj, was[0] && was[1], a.tolerance);
      T w[2];
      for (int k = 0; k < 2; ++k) w[k] = c.present[k] && c.overlap[k] > T(0) ? c.weight[k] : T(0);
      Vec3<T> xi_k[2] = {stored[0], stored[1]};
      springs_from_stored(was, w, xi_k);
      // The points share the pair's effective mass (head of the file).
      const T inv_mass_sum = (p.inv_mass[i] + p.inv_mass[j]) * (w[0] + w[1]);
      Vec3<T> f_j{0, 0, 0}, t_j{0, 0, 0};
      const auto& constants = a.constants[p.material[i] * a.materials + p.material[j]];
      for (int k = 0; k < 2; ++k) {
        if (!(w[k] > T(0))) {
          stored[k] = {0, 0, 0};
          touching[k] = 0;
          continue;
        }
        ContactGeometry<T> g;
        g.normal = c.normal[k];
        g.overlap = c.overlap[k];
        g.branch_i = c.point[k] - xi;
        g.branch_j = c.point[k] - xj;
        const Vec3<T> vj_point = p.velocity[j] + cross(p.angular_velocity[j], g.branch_j);
        const ContactKinematics<T> kin = point_kinematics(vi, wi, g.branch_i, vj_point, p.angular_velocity[j], inv_mass_sum,
                                                          ri * rj / (ri + rj), p.inv_inertia[i] + p.inv_inertia[j]);
        const ContactResult<T> r = Model::evaluate(constants, g, kin, a.clock, xi_k[k]);
        f_sum += w[k] * r.force_i;
        t_sum += w[k] * r.torque_i;
        f_j -= w[k] * r.force_i;
        t_j += w[k] * r.torque_j;
        stored[k] = w[k] * xi_k[k];
        touching[k] = 1;
        ++sums.contacts;
        sums.largest_overlap_m = std::max(sums.largest_overlap_m, double(g.overlap));
      }
      const std::int32_t s = a.share[q];
      buf.force_j[s] = f_j;
      buf.torque_j[s] = t_j;
      buf.share_touching[s] = touching[0] | touching[1];
    }
    p.force[i] = f_sum;
    p.torque[i] = t_sum;
  }
  return sums;
}

}  // namespace mixstress
