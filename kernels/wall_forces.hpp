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

#include "parallel.hpp"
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
MIXSTRESS_INLINE void wall_contact(const ParticleView<T>& p, std::int64_t i, const PlacedWall<T, Geometry>& w,
                         const RigidMotionZ<T>& motion, const PairTable<T>& table, Vec3<T>& xi_hist, std::uint32_t& touching,
                         T dt, Vec3<T>& fi, Vec3<T>& ti, WallLoad<T>& load, Mat3<T>* stress) {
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
  kin.sqrt_m_eff = T(1) / std::sqrt(p.inv_mass[i]);
  kin.r_eff = r;
  kin.inv_inertia_sum = p.inv_inertia[i];
  Vec3<T> xi{0, 0, 0};
  if constexpr (Model::has_history)
    if (touching & bit) xi = xi_hist;
  const ContactResult<T> res = Model::evaluate(table.constants[p.material[i] * table.materials + w.material], g, kin, dt, xi);
  if constexpr (Model::has_history) xi_hist = xi;
  touching |= bit;
  fi += res.force_i;
  ti += res.torque_i;
  if (stress) add_outer(*stress, res.force_i, g.branch_i);
  load.force -= res.force_i;
  load.torque += res.torque_j;
  load.contacts += 1;
}

// Everything the wall pass needs, gathered once per step.
template <class T>
struct WallPass {
  const WallGroups<T>* groups;
  int pieces;
  const RigidMotionZ<T>* motion;  // per piece
  Vec3<T>* history;                // n x pieces, m
  std::uint32_t* touching;         // n, bit k: touched piece k last step
  const std::uint32_t* near;       // n, bit k: piece k within the near shell since the last near build
  Mat3<T>* stress = nullptr;       // n, if set: add f (x) l of every wall contact (sampling steps)
};

// Adds all wall contacts of particle i to fi, ti and to the block's loads
// (one per piece). Pieces not marked near for this particle are skipped: they
// cannot touch it before the next build.
template <class Model, class T>
MIXSTRESS_INLINE void walls_on_particle(const ParticleView<T>& p, std::int64_t i, const WallPass<T>& w, const PairTable<T>& table,
                                        T dt, Vec3<T>& fi, Vec3<T>& ti, WallLoad<T>* block_load) {
  const std::uint32_t near = w.near[i];
  std::uint32_t mask = w.touching[i] & near;
  if (near != 0) {
    Vec3<T>* hrow = w.history + std::size_t(i) * w.pieces;
    std::apply([&](const auto&... group) {
      ([&] {
        for (const auto& piece : group)
          if (near & (std::uint32_t(1) << piece.piece))
            wall_contact<Model>(p, i, piece, w.motion[piece.piece], table, hrow[piece.piece], mask, dt, fi, ti,
                                block_load[piece.piece], w.stress ? w.stress + i : nullptr);
      }(), ...);
    }, *w.groups);
  }
  w.touching[i] = mask;
}

// Marks, per particle, the pieces within r + skin (at the build; particles
// and walls each move less than half the skin before the next build). With
// `among`, only the pieces marked there are tested (the near shell narrows
// the neighbour build's marks).
template <class T>
void mark_near_walls(const ParticleStore<T>& p, const WallGroups<T>& groups, const RigidMotionZ<T>* motion, T skin,
                     std::vector<std::uint32_t>& near, const std::uint32_t* among = nullptr) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  near.resize(n);
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    std::uint32_t m = 0;
    const std::uint32_t candidates = among ? among[i] : ~std::uint32_t(0);
    if (candidates != 0)
      std::apply([&](const auto&... group) {
        ([&] {
          for (const auto& piece : group) {
            if (!(candidates & (std::uint32_t(1) << piece.piece))) continue;
            const RigidMotionZ<T>& mo = motion[piece.piece];
            Vec3<T> nb;
            T ov;
            if (piece.geometry.contact(rotate_z(p.position[i], mo.cos_theta, -mo.sin_theta), p.radius[i] + skin, nb, ov))
              m |= std::uint32_t(1) << piece.piece;
          }
        }(), ...);
      }, groups);
    near[i] = m;
  }
}

}  // namespace mixstress
