#pragma once
// The rods' wall contacts (RodSimulation, host/rod_simulation.hpp): per
// particle of a block, per wall piece marked as a candidate, the capsule's
// up to two points against the piece in its frame (capsule_wall,
// kernels/capsule_walls.hpp, scalar: it branches by piece type); each
// touching point listed into lanes (rod_wall_lanes.hpp), where the model
// runs vectorised with the piece's surface velocity at the point (a piece
// turning about z at omega: v_wall = omega e_z x point, as the sphere wall
// lanes, wall_lanes.hpp), scaled by the point's weight; the results added
// in listing order. History per (particle, piece, point) at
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
#include "rod_wall_lanes.hpp"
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

// One particle against one piece: its touching points listed into the
// lanes from `count` on (their springs carried, springs_from_stored), the
// touching bits of the others cleared.
template <class Model, class T, class Geometry>
MIXSTRESS_INLINE void list_rod_wall_points(const RodWallArgs<T, Model>& a, std::int64_t i, const PlacedWall<T, Geometry>& piece,
                                           std::uint64_t& mask, const RodWallLanes<T>& l, std::int64_t& count) {
  const ParticleView<T> p = a.p;
  const RigidMotionZ<T> mo = a.motion[piece.piece];
  const Vec3<T> x = p.position[i], e = body_axis(p.orientation[i]);
  const T r = p.radius[i];
  const CapsuleWallContacts<T> c =
      capsule_wall(piece.geometry, rotate_z(x, mo.cos_theta, -mo.sin_theta), rotate_z(e, mo.cos_theta, -mo.sin_theta), p.half_length[i], r);
  const Vec3<T>* stored = a.history + (std::size_t(i) * a.pieces + piece.piece) * 2;
  const int bit = 2 * piece.piece;
  const bool was[2] = {((mask >> bit) & 1u) != 0, ((mask >> (bit + 1)) & 1u) != 0};
  T w[2];
  for (int k = 0; k < 2; ++k) w[k] = c.present[k] && c.overlap[k] > T(0) ? c.weight[k] : T(0);
  Vec3<T> xi_k[2] = {was[0] ? stored[0] : Vec3<T>{0, 0, 0}, was[1] ? stored[1] : Vec3<T>{0, 0, 0}};
  springs_from_stored(was, w, xi_k);
  const T inv_mass_sum = p.inv_mass[i] * (w[0] + w[1]);  // the points share the mass (rod_pair_pass.hpp)
  for (int k = 0; k < 2; ++k) {
    if (!(w[k] > T(0))) {
      mask &= ~(std::uint64_t(1) << (bit + k));
      continue;
    }
    mask |= std::uint64_t(1) << (bit + k);
    const Vec3<T> point = rotate_z(c.point[k], mo.cos_theta, mo.sin_theta);
    store_rod_lane_vec(l.normal(), count, rotate_z(c.normal[k], mo.cos_theta, mo.sin_theta));
    l.overlap()[count] = c.overlap[k];
    store_rod_lane_vec(l.branch(), count, point - x);
    store_rod_lane_vec(l.point(), count, point);
    store_rod_lane_vec(l.v(), count, p.velocity[i]);
    store_rod_lane_vec(l.w(), count, p.angular_velocity[i]);
    l.omega()[count] = mo.omega_rad_s;
    l.inv_mass_sum()[count] = inv_mass_sum;
    l.radius()[count] = r;
    l.inv_inertia()[count] = p.inv_inertia[i];
    store_rod_lane_vec(l.h(), count, xi_k[k]);
    l.weight()[count] = w[k];
    l.pair_constants()[count] = p.material[i] * a.materials + piece.material;
    l.particle()[count] = std::int32_t(i);
    l.slot()[count] = bit + k;
    ++count;
  }
}

// The listed points' results in listing order: each rod's sum added once,
// the springs stored, the pieces' loads summed.
template <class Model, class T>
void add_rod_wall_lanes(const RodWallArgs<T, Model>& a, const RodWallLanes<T>& l, std::int64_t count, WallLoad<T>* load) {
  for (std::int64_t k = 0; k < count;) {
    const std::int32_t i = l.particle()[k];
    Vec3<T> f_sum{0, 0, 0}, t_sum{0, 0, 0};
    do {
      const int slot = l.slot()[k], piece = slot / 2;
      const Vec3<T> f = rod_lane_vec(l.f(), k);
      f_sum += f;
      t_sum += rod_lane_vec(l.ti(), k);
      WallLoad<T>& to = load[piece];
      to.force -= f;
      to.torque += rod_lane_vec(l.tj(), k);
      to.contacts += 1;
      to.largest_overlap_m = std::max(to.largest_overlap_m, l.overlap()[k]);
      a.history[(std::size_t(i) * a.pieces + piece) * 2 + (slot & 1)] = rod_lane_vec(l.h(), k);
      ++k;
    } while (k < count && l.particle()[k] == i);
    a.p.force[i] += f_sum;
    a.p.torque[i] += t_sum;
  }
}

// The touching points of particles [first, last) listed into `lanes` in
// rounds; round(count) runs on each full round and the last (a rod's
// points in one round). The touching bits in a.touching are updated.
template <class Model, class T, class Round>
MIXSTRESS_INLINE void list_rod_wall_rounds(const RodWallArgs<T, Model>& a, std::int64_t first, std::int64_t last, const RodWallLanes<T>& l,
                                           Round&& round) {
  std::int64_t count = 0;
  const auto flush = [&] {
    if (count == 0) return;
    round(count);
    count = 0;
  };
  for (std::int64_t i = first; i < last; ++i) {
    const std::uint32_t cand = a.candidates[i];
    std::uint64_t mask = a.touching[i];
    if (cand == 0 && mask == 0) continue;
    if (count + 2 * a.pieces > kRodWallLaneCapacity) flush();
    std::apply(
        [&](const auto&... group) {
          (
              [&] {
                for (const auto& piece : group) {
                  if (cand & (std::uint32_t(1) << piece.piece)) list_rod_wall_points(a, i, piece, mask, l, count);
                  else mask &= ~(std::uint64_t(3) << (2 * piece.piece));
                }
              }(),
              ...);
        },
        *a.groups);
    a.touching[i] = mask;
  }
  flush();
}

// The wall contacts of particles [first, last) added to their force and
// torque; the loads of the pieces into `load` (zeroed here, one per piece).
// `lanes`: the thread's (rod_wall_lanes.hpp).
template <class Model, class T>
void rod_walls_range(const RodWallArgs<T, Model>& a, std::int64_t first, std::int64_t last, WallLoad<T>* load,
                     const RodWallLanes<T>& lanes) {
  std::fill(load, load + a.pieces, WallLoad<T>{});
  list_rod_wall_rounds(a, first, last, lanes, [&](std::int64_t count) {
    evaluate_rod_wall_lanes<Model>(lanes, count, a.constants, a.clock);
    add_rod_wall_lanes(a, lanes, count, load);
  });
}

}  // namespace mixstress
