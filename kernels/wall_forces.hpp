#pragma once
// Forces between particles and the analytic wall pieces of a scene, in one
// pass over the particles. Pieces are grouped by geometry type (a tuple of
// flat arrays), so the inner loops are monomorphic: no virtual call or variant
// dispatch per particle. A piece may rotate about the z axis (the impeller):
// the particle is taken into the piece's frame, the contact found there and
// turned back. Each piece's load (force, torque about the origin) is reduced
// per fixed block of particles, so it does not depend on the thread count.
#include <cstdint>
#include <tuple>
#include <vector>

#include "contact_model.hpp"
#include "particle_store.hpp"
#include "reductions.hpp"
#include "wall_geometry.hpp"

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
  WallLoad& operator+=(const WallLoad& o) {
    force += o.force; torque += o.torque; contacts += o.contacts;
    return *this;
  }
};

template <class T, class Geometry>
struct PlacedWall {
  Geometry geometry;
  int piece;     // index into the scene's list of pieces (history column, load slot)
  int material;
};

template <class T>
using WallGroups = std::tuple<std::vector<PlacedWall<T, PlaneWall<T>>>, std::vector<PlacedWall<T, CylinderInsideWall<T>>>,
                              std::vector<PlacedWall<T, DiscPrism<T>>>, std::vector<PlacedWall<T, RectanglePrism<T>>>,
                              std::vector<PlacedWall<T, ArcBandPrism<T>>>>;

inline constexpr int kMaxWallPieces = 32;  // bits of the per-particle contact mask

// Contact of particle i with one wall piece; adds to fi, ti and the load.
// Bit `piece` of `touching` says whether the particle touched the piece in the
// previous step (then xi_hist holds the spring), so the history row is only
// read and written while a contact lasts.
template <class Model, class T, class Geometry>
inline void wall_contact(const ParticleStore<T>& p, std::int64_t i, const PlacedWall<T, Geometry>& w,
                         const RigidMotionZ<T>& motion, const PairTable<T>& table, Vec3<T>& xi_hist, std::uint32_t& touching,
                         T dt, Vec3<T>& fi, Vec3<T>& ti, WallLoad<T>& load) {
  const std::uint32_t bit = std::uint32_t(1) << w.piece;
  const Vec3<T> x = p.position[i];
  const T r = p.radius[i];
  const T c = motion.cos_theta, s = motion.sin_theta, omega = motion.omega_rad_s;
  Vec3<T> n_body;
  T overlap;
  if (!w.geometry.contact(rotate_z(x, c, -s), r, n_body, overlap)) {
    touching &= ~bit;
    return;
  }
  ContactGeometry<T> g;
  g.normal = rotate_z(n_body, c, s);
  g.overlap = overlap;
  g.branch_i = -(r - T(0.5) * overlap) * g.normal;
  const Vec3<T> contact_point = x + g.branch_i;
  g.branch_j = contact_point;  // so that torque_j is the torque on the wall about the origin
  const Vec3<T> v_wall{-omega * contact_point.y, omega * contact_point.x, T(0)};
  ContactKinematics<T> kin;
  kin.v_rel = (p.velocity[i] + cross(p.angular_velocity[i], g.branch_i)) - v_wall;
  kin.w_rel = p.angular_velocity[i] - Vec3<T>{0, 0, omega};
  kin.m_eff = T(1) / p.inv_mass[i];
  kin.r_eff = r;
  kin.inv_inertia_sum = p.inv_inertia[i];
  Vec3<T> xi{0, 0, 0};
  if constexpr (Model::has_history)
    if (touching & bit) xi = xi_hist;
  const ContactResult<T> res = Model::evaluate(table(p.material[i], w.material), g, kin, dt, xi);
  if constexpr (Model::has_history) xi_hist = xi;
  touching |= bit;
  fi += res.force_i;
  ti += res.torque_i;
  load.force -= res.force_i;
  load.torque += res.torque_j;
  load.contacts += 1;
}

// Adds the walls' forces and torques to every particle. `history` has one
// row of `pieces` tangential displacements per particle and `touching` one
// bit mask per particle; `motion[k]` and `load[k]` belong to piece k.
template <class Model, class T>
void wall_forces(ParticleStore<T>& p, const WallGroups<T>& groups, int pieces, const RigidMotionZ<T>* motion,
                 const PairTable<T>& table, std::vector<Vec3<T>>& history, std::vector<std::uint32_t>& touching, T dt,
                 std::vector<WallLoad<T>>& block_loads, WallLoad<T>* load) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const std::int64_t blocks = block_count(n);
  block_loads.assign(std::size_t(blocks) * pieces, WallLoad<T>{});
#pragma omp parallel for schedule(static)
  for (std::int64_t b = 0; b < blocks; ++b) {
    WallLoad<T>* bl = block_loads.data() + std::size_t(b) * pieces;
    const std::int64_t end = std::min(n, (b + 1) * kReductionBlock);
    for (std::int64_t i = b * kReductionBlock; i < end; ++i) {
      Vec3<T> fi = p.force[i], ti = p.torque[i];
      Vec3<T>* hrow = history.data() + std::size_t(i) * pieces;
      std::uint32_t mask = touching[i];
      std::apply([&](const auto&... group) {
        ([&] {
          for (const auto& w : group)
            wall_contact<Model>(p, i, w, motion[w.piece], table, hrow[w.piece], mask, dt, fi, ti, bl[w.piece]);
        }(), ...);
      }, groups);
      touching[i] = mask;
      p.force[i] = fi;
      p.torque[i] = ti;
    }
  }
  for (int k = 0; k < pieces; ++k) {
    WallLoad<T> total;
    for (std::int64_t b = 0; b < blocks; ++b) total += block_loads[std::size_t(b) * pieces + k];
    load[k] = total;
  }
}

}  // namespace mixstress
