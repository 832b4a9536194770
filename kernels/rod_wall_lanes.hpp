#pragma once
// The rods' wall law over many touching points at once (rod_wall_pass.hpp
// lists a block's points into these lanes, the scalar geometry having
// branched by piece type): per point the kinematics with the piece's
// surface velocity and the scene's model, the results scaled by the point's
// weight. One branch-free loop the compiler vectorises, as the spheres'
// wall lanes (wall_lanes.hpp). The lanes lie in a thread's pair lanes
// (RodLaneStorage, rod_lanes.hpp): the wall pass of a block runs after that
// thread's pair rounds, whose lanes it no longer needs.
#include <cmath>
#include <cstdint>

#include "contact_model.hpp"
#include "rod_contact.hpp"
#include "rod_lanes.hpp"
#include "simd.hpp"

namespace mixstress {

inline constexpr std::int64_t kRodWallLaneCapacity = kRodLaneChunk;

template <class T>
struct RodWallLanes : LaneArrays<T, kRodLaneStride> {
  using B = LaneArrays<T, kRodLaneStride>;
  T* field(int f) const { return B::real + f * kRodLaneStride; }
  // Inputs per touching point (lab frame); Vec3s in three consecutive fields.
  T* normal() const { return field(0); }         // unit, wall -> rod
  T* overlap() const { return field(3); }        // m
  T* branch() const { return field(4); }         // m, point - rod centre
  T* point() const { return field(7); }          // m, the contact point (the piece's torque is about the origin)
  T* v() const { return field(10); }             // m/s, rod centre
  T* w() const { return field(13); }             // rad/s
  T* omega() const { return field(16); }         // rad/s, the piece's rate about z
  T* inv_mass_sum() const { return field(17); }  // 1/kg, the rod's, times the points' weights (rod_pair_pass.hpp)
  T* radius() const { return field(18); }        // m
  T* inv_inertia() const { return field(19); }   // 1/(kg m^2)
  T* h() const { return field(20); }             // m, w xi: in, the point's spring; out, the new one
  T* weight() const { return field(23); }
  // Outputs, scaled by the weight.
  T* f() const { return field(24); }   // N on the rod
  T* ti() const { return field(27); }  // N m on the rod about its centre
  T* tj() const { return field(30); }  // N m on the piece about the origin
  std::int32_t* pair_constants() const { return B::template int_field<0>(); }
  std::int32_t* particle() const { return B::template int_field<1>(); }
  std::int32_t* slot() const { return B::template int_field<2>(); }  // 2 piece + point
};
inline constexpr int kRodWallLaneInputs = 24;
static_assert(33 <= kRodLaneReals, "the wall lanes lie in the pair lanes");

template <class T>
RodWallLanes<T> rod_wall_lanes(const RodLanes<T>& pair_lanes) {
  RodWallLanes<T> l;
  l.real = pair_lanes.real;
  l.index = pair_lanes.index;
  return l;
}

// The law over points [0, count), in whole vectors: the lanes past count
// are copies of the last point (finite inputs, results unused).
template <class Model, class T>
void evaluate_rod_wall_lanes(const RodWallLanes<T>& in, std::int64_t count,
                             const typename Model::template Constants<T>* __restrict constants, ContactClock<T> clock) {
  const RodWallLanes<T> l = in;
  const std::int64_t whole = whole_vectors<T>(count);
  for (int f = 0; f < kRodWallLaneInputs; ++f)
    for (std::int64_t k = count; k < whole; ++k) l.field(f)[k] = l.field(f)[count - 1];
  for (std::int64_t k = count; k < whole; ++k) l.pair_constants()[k] = l.pair_constants()[count - 1];
#pragma GCC ivdep
  for (std::int64_t k = 0; k < whole; ++k) {
    const T om = l.omega()[k], w = l.weight()[k];
    ContactGeometry<T> g;
    g.normal = rod_lane_vec(l.normal(), k);
    g.overlap = l.overlap()[k];
    g.branch_i = rod_lane_vec(l.branch(), k);
    const Vec3<T> point = rod_lane_vec(l.point(), k);
    g.branch_j = point;
    const Vec3<T> v_wall{-om * point.y, om * point.x, T(0)};
    const ContactKinematics<T> kin = point_kinematics(rod_lane_vec(l.v(), k), rod_lane_vec(l.w(), k), g.branch_i, v_wall, Vec3<T>{0, 0, om},
                                                      l.inv_mass_sum()[k], l.radius()[k], l.inv_inertia()[k]);
    Vec3<T> xi = rod_lane_vec(l.h(), k);
    const ContactResult<T> r = Model::evaluate(constants[l.pair_constants()[k]], g, kin, clock, xi);
    store_rod_lane_vec(l.f(), k, w * r.force_i);
    store_rod_lane_vec(l.ti(), k, w * r.torque_i);
    store_rod_lane_vec(l.tj(), k, w * r.torque_j);
    store_rod_lane_vec(l.h(), k, w * xi);
  }
}

}  // namespace mixstress
