#pragma once
// Forces between particles and the analytic wall pieces of a scene, per
// block of particles inside the finish pass: contacts listed piece by piece
// into lanes, the law evaluated over the lanes (wall_lanes.hpp). Pieces are
// grouped by geometry type (a tuple of flat arrays), so the inner loops are
// monomorphic: no virtual call or variant dispatch per particle. A piece may rotate about the z axis (the impeller):
// the particle is taken into the piece's frame, the contact found there and
// turned back. Each piece's load (force, torque about the origin) is reduced
// per fixed block of particles, so it does not depend on the thread count.
#include <cstdint>
#include <tuple>
#include <vector>

#include "parallel.hpp"
#include "contact_model.hpp"
#include "particle_store.hpp"
#include "stress_estimators.hpp"
#include "wall_geometry.hpp"
#include "wall_lanes.hpp"

namespace mixstress {

// Rotation about z by angle theta at rate omega; identity for fixed walls.
template <class T>
struct RigidMotionZ {
  T cos_theta = 1, sin_theta = 0;
  T omega_rad_s = 0;
};

template <class T>
struct WallLoad {
  Vec3<T> force{0, 0, 0};   // N, exerted by the particles on the wall
  Vec3<T> torque{0, 0, 0};  // N m about the origin
  std::int64_t contacts = 0;
  T largest_overlap_m = 0;  // of its contacts (a maximum, not a sum)
  WallLoad& operator+=(const WallLoad& o) {
    force += o.force;
    torque += o.torque;
    contacts += o.contacts;
    largest_overlap_m = std::max(largest_overlap_m, o.largest_overlap_m);
    return *this;
  }
};

template <class T, class Geometry>
struct PlacedWall {
  Geometry geometry;
  int piece;  // index into the scene's list of pieces (history column, load slot)
  int material;
};

template <class T>
using WallGroups = std::tuple<std::vector<PlacedWall<T, PlaneWall<T>>>, std::vector<PlacedWall<T, CylinderInsideWall<T>>>,
                              std::vector<PlacedWall<T, DiscPrism<T>>>, std::vector<PlacedWall<T, RectanglePrism<T>>>,
                              std::vector<PlacedWall<T, ArcBandPrism<T>>>>;

inline constexpr int kMaxWallPieces = 32;  // bits of the per-particle contact mask

// Everything the wall pass needs, gathered once per step.
template <class T>
struct WallPass {
  const WallGroups<T>* groups;
  int pieces;
  const RigidMotionZ<T>* motion;                  // per piece
  Vec3<T>* history;                               // n x pieces, m
  std::uint32_t* touching;                        // n, bit k: touched piece k last step
  const std::uint32_t* near;                      // n, bit k: piece k within the near shell since the last near build
  WallLaneStorage<T>* lanes;                      // per thread
  Mat3<T>* stress = nullptr;                      // n, if set: add f (x) l of every wall contact (sampling steps)
  StressAlternatives<T>* alternatives = nullptr;  // n, if set (with stress): the other estimators' sums
  FaceBasis<T> face_basis{};                      // their per-face basis
};

// Lists the contacts of one piece with the block's particles that have it
// marked near (among the slots `near_slots[0, m)`; the others cannot touch
// it before the next build) into the lanes from `count` on; returns the new count.
// mask[slot] holds bit `piece` set if the particle touched the piece in the
// previous step (then the history row holds the spring) and is updated.
// Branch-free: every candidate is written to the next lane, and only a
// touching one advances the count (whether it touches is close to a coin
// toss, so a branch would mispredict); the pieces' geometry is branch-free
// where it is simple (plane, cylinder).
template <bool History, class T, class Geometry>
MIXSTRESS_INLINE std::int64_t list_wall_contacts(const ParticleView<T>& p, std::int64_t first, const std::int32_t* near_slots,
                                                 std::int64_t m, const PlacedWall<T, Geometry>& piece, const WallPass<T>& w, int materials,
                                                 std::uint32_t* mask, const WallLanes<T>& l, std::int64_t count) {
  const std::uint32_t bit = std::uint32_t(1) << piece.piece;
  const RigidMotionZ<T> mo = w.motion[piece.piece];
  const Vec3<T>* hcol = w.history + piece.piece;
  std::int32_t candidates[kPairBlock];
  std::int64_t c = 0;
  for (std::int64_t k = 0; k < m; ++k) {
    candidates[c] = near_slots[k];
    c += (w.near[first + near_slots[k]] & bit) != 0;
  }
  for (std::int64_t k = 0; k < c; ++k) {
    const std::int32_t slot = candidates[k];
    const std::int64_t i = first + slot;
    const Vec3<T> x = p.position[i];
    const T r = p.radius[i];
    Vec3<T> n_body{0, 0, 0};
    T overlap = 0;
    const bool touch = piece.geometry.contact(rotate_z(x, mo.cos_theta, -mo.sin_theta), r, n_body, overlap);
    const Vec3<T> n = rotate_z(n_body, mo.cos_theta, mo.sin_theta), v = p.velocity[i], om = p.angular_velocity[i];
    Vec3<T> h{0, 0, 0};
    if constexpr (History) {
      const Vec3<T> last = hcol[std::size_t(i) * w.pieces];
      const bool lasts = (mask[slot] & bit) != 0;
      h = Vec3<T>{lasts ? last.x : T(0), lasts ? last.y : T(0), lasts ? last.z : T(0)};
    }
    mask[slot] = touch ? mask[slot] | bit : mask[slot] & ~bit;
    l.nx()[count] = n.x;
    l.ny()[count] = n.y;
    l.nz()[count] = n.z;
    l.overlap()[count] = overlap;
    l.radius()[count] = r;
    l.px()[count] = x.x;
    l.py()[count] = x.y;
    l.pz()[count] = x.z;
    l.vx()[count] = v.x;
    l.vy()[count] = v.y;
    l.vz()[count] = v.z;
    l.wx()[count] = om.x;
    l.wy()[count] = om.y;
    l.wz()[count] = om.z;
    l.omega()[count] = mo.omega_rad_s;
    l.inv_mass()[count] = p.inv_mass[i];
    l.inv_inertia()[count] = p.inv_inertia[i];
    l.hx()[count] = h.x;
    l.hy()[count] = h.y;
    l.hz()[count] = h.z;
    l.pair_constants()[count] = p.material[i] * materials + piece.material;
    l.slot()[count] = slot;
    l.piece()[count] = piece.piece;
    count += touch;
  }
  return count;
}

// The lanes' results, in lane order, added to the block's sums (per slot),
// to the pieces' loads, the history and (if set) the contact stress.
template <bool History, class T>
MIXSTRESS_INLINE void add_wall_lanes(const WallLanes<T>& l, std::int64_t count, std::int64_t first, const WallPass<T>& w,
                                     Vec3<T>* __restrict acc_f, Vec3<T>* __restrict acc_t, WallLoad<T>* __restrict load) {
  for (std::int64_t k = 0; k < count; ++k) {
    const std::int32_t o = l.slot()[k], piece = l.piece()[k];
    const Vec3<T> f{l.fx()[k], l.fy()[k], l.fz()[k]};
    acc_f[o] += f;
    acc_t[o] += Vec3<T>{l.tix()[k], l.tiy()[k], l.tiz()[k]};
    load[piece].force -= f;
    load[piece].torque += Vec3<T>{l.tjx()[k], l.tjy()[k], l.tjz()[k]};
    load[piece].contacts += 1;
    load[piece].largest_overlap_m = std::max(load[piece].largest_overlap_m, l.overlap()[k]);
    if constexpr (History) w.history[std::size_t(first + o) * w.pieces + piece] = {l.hx()[k], l.hy()[k], l.hz()[k]};
    if (w.stress) {
      const Vec3<T> branch = wall_branch(Vec3<T>{l.nx()[k], l.ny()[k], l.nz()[k]}, l.overlap()[k], l.radius()[k]);
      add_outer(w.stress[first + o], f, branch);
      if (w.alternatives) add_contact_alternatives(w.alternatives[first + o], f, branch, w.face_basis);
    }
  }
}

// All wall contacts of the particles [first, last) of a block, added to the
// block's sums acc_f, acc_t (indexed from `first`) and loads (one per piece):
// listed piece by piece (so a particle's contacts are added in the order of
// the pieces), evaluated whenever the lanes may not hold the next piece's
// candidates, and at the end.
template <class Model, class T>
void walls_on_block(const ParticleView<T>& p, std::int64_t first, std::int64_t last, const WallPass<T>& w, const PairTable<T, Model>& table,
                    ContactClock<T> clock, const WallLanes<T>& l, Vec3<T>* acc_f, Vec3<T>* acc_t, WallLoad<T>* load) {
  constexpr bool history = Model::has_history;
  const auto* constants = table.constants.data();
  // The particles with pieces near, listed branch-free; the others touch nothing.
  std::int32_t near_slots[kPairBlock];
  std::uint32_t mask[kPairBlock];
  std::int64_t m = 0;
  for (std::int64_t i = first; i < last; ++i) {
    near_slots[m] = static_cast<std::int32_t>(i - first);
    m += w.near[i] != 0;
    mask[i - first] = w.touching[i] & w.near[i];
  }
  std::int64_t count = 0;
  if (m > 0)
    std::apply(
        [&](const auto&... group) {
          (
              [&] {
                for (const auto& piece : group) {
                  if (count + m > kWallLaneCapacity) {
                    evaluate_wall_lanes<Model>(l, count, constants, clock);
                    add_wall_lanes<history>(l, count, first, w, acc_f, acc_t, load);
                    count = 0;
                  }
                  count = list_wall_contacts<history>(p, first, near_slots, m, piece, w, table.materials, mask, l, count);
                }
              }(),
              ...);
        },
        *w.groups);
  for (std::int64_t i = first; i < last; ++i) w.touching[i] = mask[i - first];
  if (count == 0) return;
  evaluate_wall_lanes<Model>(l, count, constants, clock);
  add_wall_lanes<history>(l, count, first, w, acc_f, acc_t, load);
}

// The pieces within reach (r + skin) of a particle at x, as a mask (at the
// build; particles and walls each move less than half the skin before the
// next build). Only the pieces in `candidates` are tested (the near shell
// narrows the neighbour build's marks). host/openmp/wall_marks.hpp marks
// every particle.
template <class T>
MIXSTRESS_INLINE std::uint32_t near_walls_of(const WallGroups<T>& groups, const RigidMotionZ<T>* motion, Vec3<T> x, T reach,
                                             std::uint32_t candidates) {
  std::uint32_t m = 0;
  if (candidates != 0)
    std::apply(
        [&](const auto&... group) {
          (
              [&] {
                for (const auto& piece : group) {
                  if (!(candidates & (std::uint32_t(1) << piece.piece))) continue;
                  const RigidMotionZ<T>& mo = motion[piece.piece];
                  Vec3<T> nb;
                  T ov;
                  if (piece.geometry.contact(rotate_z(x, mo.cos_theta, -mo.sin_theta), reach, nb, ov)) m |= std::uint32_t(1) << piece.piece;
                }
              }(),
              ...);
        },
        groups);
  return m;
}

}  // namespace mixstress
