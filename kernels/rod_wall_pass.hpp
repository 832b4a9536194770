#pragma once
// The rods' wall contacts (RodSimulation, host/rod_simulation.hpp): per
// particle of a block, per wall piece marked as a candidate, the capsule's
// up to two points against the piece in its frame (capsule_wall,
// kernels/capsule_walls.hpp), each touching point through the model with
// the piece's surface velocity there (a piece turning about z at omega:
// v_wall = omega e_z x point, as the sphere wall lanes, wall_lanes.hpp),
// scaled by the point's weight. History per (particle, piece, point) at
// (i * pieces + piece) * 2 + k as w xi (kernels/rod_contact.hpp), touching
// bit 2 piece + k. Loads per block and piece (the host reduces them in
// block order, so they do not depend on the thread count).
#include <algorithm>
#include <cstdint>
#include <tuple>

#include "capsule_walls.hpp"
#include "contact_params.hpp"
#include "particle_store.hpp"
#include "rigid_rotation.hpp"
#include "rod_contact.hpp"
#include "wall_forces.hpp"

namespace mixstress {

template <class T, class Model>
struct RodWallArgs {
  ParticleView<T> p;
  const WallGroups<T>* groups;
  int pieces;
  const RigidMotionZ<T>* motion;    // per piece
  Vec3<T>* history;                 // n x pieces x 2, m: w xi
  std::uint64_t* touching;          // n, bit 2 piece + k
  const std::uint32_t* candidates;  // n, bit piece: within reach since the last mark
  const typename Model::template Constants<T>* constants;
  int materials;
  ContactClock<T> clock;
};

// One particle against one piece.
template <class Model, class T, class Geometry>
MIXSTRESS_INLINE void rod_wall_contact(const RodWallArgs<T, Model>& a, std::int64_t i, const PlacedWall<T, Geometry>& piece,
                                       std::uint64_t& mask, Vec3<T>& f_sum, Vec3<T>& t_sum, WallLoad<T>& load) {
  const ParticleView<T> p = a.p;
  const RigidMotionZ<T> mo = a.motion[piece.piece];
  const Vec3<T> x = p.position[i], e = body_axis(p.orientation[i]), v = p.velocity[i], om = p.angular_velocity[i];
  const T r = p.radius[i];
  const CapsuleWallContacts<T> c =
      capsule_wall(piece.geometry, rotate_z(x, mo.cos_theta, -mo.sin_theta), rotate_z(e, mo.cos_theta, -mo.sin_theta), p.half_length[i], r);
  Vec3<T>* stored = a.history + (std::size_t(i) * a.pieces + piece.piece) * 2;
  const int bit = 2 * piece.piece;
  const bool was[2] = {((mask >> bit) & 1u) != 0, ((mask >> (bit + 1)) & 1u) != 0};
  T w[2];
  for (int k = 0; k < 2; ++k) w[k] = c.present[k] && c.overlap[k] > T(0) ? c.weight[k] : T(0);
  Vec3<T> xi_k[2] = {was[0] ? stored[0] : Vec3<T>{0, 0, 0}, was[1] ? stored[1] : Vec3<T>{0, 0, 0}};
  springs_from_stored(was, w, xi_k);
  const auto& constants = a.constants[p.material[i] * a.materials + piece.material];
  const T inv_mass_sum = p.inv_mass[i] * (w[0] + w[1]);  // the points share the mass (rod_pair_pass.hpp)
  for (int k = 0; k < 2; ++k) {
    if (!(w[k] > T(0))) {
      mask &= ~(std::uint64_t(1) << (bit + k));
      continue;
    }
    ContactGeometry<T> g;
    g.normal = rotate_z(c.normal[k], mo.cos_theta, mo.sin_theta);
    g.overlap = c.overlap[k];
    const Vec3<T> point = rotate_z(c.point[k], mo.cos_theta, mo.sin_theta);
    g.branch_i = point - x;
    g.branch_j = point;  // the load's torque is about the origin
    const T rate = mo.omega_rad_s;
    const Vec3<T> v_wall{-rate * point.y, rate * point.x, T(0)};
    const ContactKinematics<T> kin = point_kinematics(v, om, g.branch_i, v_wall, Vec3<T>{0, 0, rate}, inv_mass_sum, r, p.inv_inertia[i]);
    const ContactResult<T> res = Model::evaluate(constants, g, kin, a.clock, xi_k[k]);
    const Vec3<T> f = w[k] * res.force_i;
    f_sum += f;
    t_sum += w[k] * res.torque_i;
    load.force -= f;
    load.torque += w[k] * res.torque_j;
    load.contacts += 1;
    load.largest_overlap_m = std::max(load.largest_overlap_m, g.overlap);
    stored[k] = w[k] * xi_k[k];
    mask |= std::uint64_t(1) << (bit + k);
  }
}

// The wall contacts of particles [first, last) added to their force and
// torque; the loads of the pieces into `load` (zeroed here, one per piece).
template <class Model, class T>
void rod_walls_range(const RodWallArgs<T, Model>& a, std::int64_t first, std::int64_t last, WallLoad<T>* load) {
  std::fill(load, load + a.pieces, WallLoad<T>{});
  for (std::int64_t i = first; i < last; ++i) {
    const std::uint32_t cand = a.candidates[i];
    std::uint64_t mask = a.touching[i];
    if (cand == 0 && mask == 0) continue;
    Vec3<T> f_sum{0, 0, 0}, t_sum{0, 0, 0};
    std::apply(
        [&](const auto&... group) {
          (
              [&] {
                for (const auto& piece : group) {
                  if (cand & (std::uint32_t(1) << piece.piece)) rod_wall_contact(a, i, piece, mask, f_sum, t_sum, load[piece.piece]);
                  else mask &= ~(std::uint64_t(3) << (2 * piece.piece));
                }
              }(),
              ...);
        },
        *a.groups);
    a.touching[i] = mask;
    a.p.force[i] += f_sum;
    a.p.torque[i] += t_sum;
  }
}

}  // namespace mixstress
