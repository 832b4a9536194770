#pragma once
// The wall contact law evaluated across many contacts at once, as the pair
// pass does for pairs (contact_lanes.hpp): the wall pass finds a particle's
// contacts with the pieces (scalar: the geometry branches by piece type),
// lists each touching one into these lanes, and the model runs over the lanes
// in one branch-free, vectorised loop. Evaluated one at a time, a wall
// contact's dependent chain with its square root and divisions cost more
// than its geometry (docs/performance.md).
#include <cstdint>
#include <vector>

#include "contact_model.hpp"
#include "lane_arrays.hpp"
#include "simd.hpp"

namespace mixstress {

// Contacts listed before the lanes are evaluated and emptied; a particle
// adds at most kMaxWallPieces (32), so a block is done in a few rounds.
inline constexpr std::int64_t kWallLaneCapacity = 256;
// Room per field: the law runs in whole vectors (kLaneWidth) past the count.
inline constexpr std::int64_t kWallLaneStride = kWallLaneCapacity + 16;

template <class T>
struct WallLanes : LaneArrays<T, kWallLaneStride> {
  using B = LaneArrays<T, kWallLaneStride>;
  // Inputs, per listed contact (lab frame).
  T* nx() const { return B::template field<0>(); }  // unit normal, wall -> particle centre
  T* ny() const { return B::template field<1>(); }
  T* nz() const { return B::template field<2>(); }
  T* overlap() const { return B::template field<3>(); }  // m
  T* radius() const { return B::template field<4>(); }   // m
  T* px() const { return B::template field<5>(); }       // m, particle centre
  T* py() const { return B::template field<6>(); }
  T* pz() const { return B::template field<7>(); }
  T* vx() const { return B::template field<8>(); }  // m/s
  T* vy() const { return B::template field<9>(); }
  T* vz() const { return B::template field<10>(); }
  T* wx() const { return B::template field<11>(); }  // rad/s
  T* wy() const { return B::template field<12>(); }
  T* wz() const { return B::template field<13>(); }
  T* omega() const { return B::template field<14>(); }        // rad/s, the piece's rate about z (0: fixed)
  T* inv_mass() const { return B::template field<15>(); }     // 1/kg
  T* inv_inertia() const { return B::template field<16>(); }  // 1/(kg m^2)
  T* hx() const { return B::template field<17>(); }           // m, tangential spring (in: last step's, out: new)
  T* hy() const { return B::template field<18>(); }
  T* hz() const { return B::template field<19>(); }
  // Outputs.
  T* fx() const { return B::template field<20>(); }  // N on the particle
  T* fy() const { return B::template field<21>(); }
  T* fz() const { return B::template field<22>(); }
  T* tix() const { return B::template field<23>(); }  // N m on the particle about its centre
  T* tiy() const { return B::template field<24>(); }
  T* tiz() const { return B::template field<25>(); }
  T* tjx() const { return B::template field<26>(); }  // N m on the piece about the origin
  T* tjy() const { return B::template field<27>(); }
  T* tjz() const { return B::template field<28>(); }
  // The pair table's index; bookkeeping: the particle's place in its block, the piece.
  std::int32_t* pair_constants() const { return B::template int_field<0>(); }
  std::int32_t* slot() const { return B::template int_field<1>(); }
  std::int32_t* piece() const { return B::template int_field<2>(); }
};

// Storage for the wall lanes of one thread.
template <class T>
struct WallLaneStorage : LaneArraysStorage<T, kWallLaneStride, 29, 3> {
  WallLanes<T> lanes() {
    WallLanes<T> l;
    l.real = this->real.data();
    l.index = this->index.data();
    return l;
  }
};

// Contact point minus the particle centre.
template <class T>
MIXSTRESS_INLINE Vec3<T> wall_branch(Vec3<T> normal, T overlap, T radius) {
  return -(radius - T(0.5) * overlap) * normal;
}

// The wall contact law over lanes [0, count): the contact point, the piece's
// velocity there (rotation about z), then the scene's model with the
// particle's radius as rolling radius. torque_j is the torque on the piece
// about the origin (branch_j = the contact point).
template <class Model, class T>
void evaluate_wall_lanes(const WallLanes<T>& in, std::int64_t count, const typename Model::template Constants<T>* __restrict constants,
                         ContactClock<T> clock) {
  const WallLanes<T> l = in;  // a local copy (see evaluate_lanes)
  // Whole vectors, as in evaluate_lanes: a block lists ~3 wall contacts, so
  // the scalar remainder loop would do nearly all the work.
  const std::int64_t whole = whole_vectors<T>(count);
#pragma GCC ivdep
  for (std::int64_t k = 0; k < whole; ++k) {
    const T om = l.omega()[k], rad = l.radius()[k];
    ContactGeometry<T> g;
    g.normal = Vec3<T>{l.nx()[k], l.ny()[k], l.nz()[k]};
    g.overlap = l.overlap()[k];
    g.branch_i = wall_branch(g.normal, g.overlap, rad);
    const Vec3<T> contact_point = Vec3<T>{l.px()[k], l.py()[k], l.pz()[k]} + g.branch_i;
    g.branch_j = contact_point;
    const Vec3<T> w{l.wx()[k], l.wy()[k], l.wz()[k]};
    const Vec3<T> v_wall{-om * contact_point.y, om * contact_point.x, T(0)};
    ContactKinematics<T> kin;
    kin.v_rel = (Vec3<T>{l.vx()[k], l.vy()[k], l.vz()[k]} + cross(w, g.branch_i)) - v_wall;
    kin.w_rel = w - Vec3<T>{0, 0, om};
    kin.sqrt_m_eff = T(1) / std::sqrt(l.inv_mass()[k]);
    kin.r_eff = rad;
    kin.inv_inertia_sum = l.inv_inertia()[k];
    Vec3<T> xi = lane_spring(l, k);
    const ContactResult<T> r = Model::evaluate(constants[l.pair_constants()[k]], g, kin, clock, xi);
    store_lane_result(l, k, xi, r);
  }
}

}  // namespace mixstress
