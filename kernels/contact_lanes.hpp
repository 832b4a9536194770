#pragma once
// The contact law evaluated across many contacts at once. The pair pass
// lists the touching pairs of a block of particles into "lanes" (one flat
// array per quantity, so lane k of every array is contact k) and then runs
// the model over the lanes in one branch-free loop that the compiler turns
// into SIMD code (8 contacts per AVX-512 instruction in double). A scalar
// contact is a dependent chain of ~40 operations with square roots and
// divisions; across lanes those chains run side by side (docs/performance.md).
// On a GPU a lane is a thread.
#include <cstdint>
#include <vector>

#include "contact_model.hpp"
#include "simd.hpp"
#include "sphere_contact.hpp"

namespace mixstress {

template <class T>
struct ContactLanes {
  // Inputs, per listed contact.
  T *__restrict dx, *__restrict dy, *__restrict dz;        // m, x_i - x_j
  T *__restrict r_i, *__restrict r_j;                      // m
  T *__restrict inv_mass_sum;                              // 1/kg, 1/m_i + 1/m_j
  T *__restrict inv_inertia_sum;                           // 1/(kg m^2)
  T *__restrict vx, *__restrict vy, *__restrict vz;        // m/s, v_i - v_j (centres)
  T *__restrict wix, *__restrict wiy, *__restrict wiz;     // rad/s
  T *__restrict wjx, *__restrict wjy, *__restrict wjz;     // rad/s
  T *__restrict hx, *__restrict hy, *__restrict hz;        // m, tangential spring (in: last step's, out: new)
  std::int32_t* __restrict pair_constants;                 // index into the pair table
  // Outputs.
  T *__restrict fx, *__restrict fy, *__restrict fz;        // N on i
  T *__restrict tix, *__restrict tiy, *__restrict tiz;     // N m on i
  T *__restrict tjx, *__restrict tjy, *__restrict tjz;     // N m on j
  // Bookkeeping: the near entry, the owner's slot, where the partner's share goes.
  std::int32_t* __restrict near_entry;
  std::int32_t* __restrict owner;
  std::int32_t* __restrict share;
  std::uint8_t* __restrict touch;  // per candidate of the block (not per listed contact)
};

inline constexpr int kLaneRealFields = 28;

// Storage for the lanes of one thread; grows only when a block lists more
// candidates than it has room for (checked outside the parallel loop).
template <class T>
struct LaneStorage {
  std::vector<T> real;
  std::vector<std::int32_t> index;  // pair_constants, near_entry, owner, share
  std::vector<std::uint8_t> touch;
  std::int64_t capacity = 0;

  void reserve(std::int64_t c) {
    if (c <= capacity) return;
    capacity = c;
    real.assign(std::size_t(kLaneRealFields) * c, T(1));  // finite in lanes never listed
    index.assign(std::size_t(4) * c, 0);
    touch.assign(std::size_t(c), 0);
  }
  ContactLanes<T> lanes() {
    T* f = real.data();
    const std::int64_t c = capacity;
    auto next = [&] { T* p = f; f += c; return p; };
    ContactLanes<T> l;
    l.dx = next(); l.dy = next(); l.dz = next();
    l.r_i = next(); l.r_j = next(); l.inv_mass_sum = next(); l.inv_inertia_sum = next();
    l.vx = next(); l.vy = next(); l.vz = next();
    l.wix = next(); l.wiy = next(); l.wiz = next();
    l.wjx = next(); l.wjy = next(); l.wjz = next();
    l.hx = next(); l.hy = next(); l.hz = next();
    l.fx = next(); l.fy = next(); l.fz = next();
    l.tix = next(); l.tiy = next(); l.tiz = next();
    l.tjx = next(); l.tjy = next(); l.tjz = next();
    l.pair_constants = index.data();
    l.near_entry = index.data() + c;
    l.owner = index.data() + 2 * c;
    l.share = index.data() + 3 * c;
    l.touch = touch.data();
    return l;
  }
};

// Sphere-sphere contact law over lanes [0, count): geometry from the centre
// offset, kinematics at the contact point, then the scene's model. An
// oriented shape lists its own geometry (closest points of two segments)
// into the same kind of lanes.
template <class Model, class T>
void evaluate_lanes(const ContactLanes<T>& in, std::int64_t count, const PairConstants<T>* __restrict constants, T dt) {
  // Local copies of the pointers: the compiler must see that no store in the
  // loop can change them.
  T *__restrict dx = in.dx, *__restrict dy = in.dy, *__restrict dz = in.dz;
  T *__restrict r_i = in.r_i, *__restrict r_j = in.r_j, *__restrict ims = in.inv_mass_sum, *__restrict iis = in.inv_inertia_sum;
  T *__restrict vx = in.vx, *__restrict vy = in.vy, *__restrict vz = in.vz;
  T *__restrict wix = in.wix, *__restrict wiy = in.wiy, *__restrict wiz = in.wiz;
  T *__restrict wjx = in.wjx, *__restrict wjy = in.wjy, *__restrict wjz = in.wjz;
  T *__restrict hx = in.hx, *__restrict hy = in.hy, *__restrict hz = in.hz;
  const std::int32_t* __restrict pc = in.pair_constants;
  T *__restrict fx = in.fx, *__restrict fy = in.fy, *__restrict fz = in.fz;
  T *__restrict tix = in.tix, *__restrict tiy = in.tiy, *__restrict tiz = in.tiz;
  T *__restrict tjx = in.tjx, *__restrict tjy = in.tjy, *__restrict tjz = in.tjz;
  // `omp simd` would privatise the model's structs into per-lane arrays and
  // give up; ivdep lets the vectoriser see through them. Whole vectors only:
  // the lanes past `count` hold stale finite data, so no scalar remainder
  // loop (which took 38 % of this loop's time at ~60 contacts per block).
  // (The mask tells the vectoriser the trip count is a whole number of vectors.)
  const std::int64_t whole = (count + kLaneWidth<T> - 1) & ~(kLaneWidth<T> - 1);
#pragma GCC ivdep
  for (std::int64_t k = 0; k < whole; ++k) {
    const ContactGeometry<T> g = sphere_sphere_geometry(Vec3<T>{dx[k], dy[k], dz[k]}, r_i[k], r_j[k]);
    const Vec3<T> wi{wix[k], wiy[k], wiz[k]}, wj{wjx[k], wjy[k], wjz[k]};
    ContactKinematics<T> kin;
    kin.v_rel = Vec3<T>{vx[k], vy[k], vz[k]} + cross(wi, g.branch_i) - cross(wj, g.branch_j);
    kin.w_rel = wi - wj;
    kin.sqrt_m_eff = T(1) / std::sqrt(ims[k]);
    kin.r_eff = r_i[k] * r_j[k] / (r_i[k] + r_j[k]);
    kin.inv_inertia_sum = iis[k];
    Vec3<T> xi{hx[k], hy[k], hz[k]};
    const ContactResult<T> r = Model::evaluate(constants[pc[k]], g, kin, dt, xi);
    hx[k] = xi.x; hy[k] = xi.y; hz[k] = xi.z;
    fx[k] = r.force_i.x; fy[k] = r.force_i.y; fz[k] = r.force_i.z;
    tix[k] = r.torque_i.x; tiy[k] = r.torque_i.y; tiz[k] = r.torque_i.z;
    tjx[k] = r.torque_j.x; tjy[k] = r.torque_j.y; tjz[k] = r.torque_j.z;
  }
}

}  // namespace mixstress
