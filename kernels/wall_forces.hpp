#pragma once
// Forces between particles and one analytic wall piece. The piece may rotate
// about the z axis (the impeller): particles are taken into the piece's frame,
// the contact is found there and turned back. The wall's load (force, torque
// about the origin) is reduced per fixed block, so it is deterministic.
#include <cstdint>
#include <vector>

#include "contact_history.hpp"
#include "contact_model.hpp"
#include "particle_store.hpp"
#include "reductions.hpp"

namespace mixstress {

// Rotation about z by angle theta at rate omega; identity for static walls.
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

// Adds the wall's force and torque to every particle it touches.
template <class Model, class T, class Geometry>
WallLoad<T> wall_forces(ParticleStore<T>& p, const Geometry& geo, const RigidMotionZ<T>& motion, int wall_material,
                        const PairTable<T>& table, WallHistory<T>& hist, T dt, std::vector<WallLoad<T>>& scratch) {
  const std::int64_t n = static_cast<std::int64_t>(p.size());
  const T c = motion.cos_theta, s = motion.sin_theta, omega = motion.omega_rad_s;
  return deterministic_sum<WallLoad<T>>(n, scratch, [&](std::int64_t i) {
    WallLoad<T> load;
    const Vec3<T> x = p.position[i];
    const T r = p.radius[i];
    Vec3<T> n_body;
    T overlap;
    if (!geo.contact(rotate_z(x, c, -s), r, n_body, overlap)) {
      if constexpr (Model::has_history) hist.tangential[i] = {0, 0, 0};
      return load;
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
    if constexpr (Model::has_history) xi = hist.tangential[i];
    const ContactResult<T> res = Model::evaluate(table(p.material[i], wall_material), g, kin, dt, xi);
    if constexpr (Model::has_history) hist.tangential[i] = xi;
    p.force[i] += res.force_i;
    p.torque[i] += res.torque_i;
    load.force = -res.force_i;
    load.torque = res.torque_j;
    load.contacts = 1;
    return load;
  });
}

}  // namespace mixstress
