#pragma once
// What a contact law receives and returns. Sign conventions: `normal` points
// from the partner j to the particle i, the overlap is positive, branch
// vectors run from each centre to the contact point, v_rel is the velocity of
// i's material point at the contact minus j's, and every result is what acts
// on i (j receives the opposite force).
#include "vec3.hpp"

namespace mixstress {

template <class T>
struct ContactGeometry {
  Vec3<T> normal;    // unit, j -> i
  T overlap;         // m, > 0
  Vec3<T> branch_i;  // m, contact point - centre of i
  Vec3<T> branch_j;  // m, contact point - centre of j (wall: unused)
};

template <class T>
struct ContactKinematics {
  Vec3<T> v_rel;      // m/s at the contact point
  Vec3<T> w_rel;      // rad/s, w_i - w_j
  T sqrt_m_eff;       // sqrt(kg): the dampers scale with sqrt(m_eff), so only the root is needed
  T r_eff;            // m, effective radius R* = r_i r_j / (r_i + r_j) (wall: r_i); also the rolling radius
  T inv_inertia_sum;  // 1/(kg m^2), 1/I_i + 1/I_j (wall: 1/I_i)
};

// Everything every slot of a model receives for one contact (pair or wall):
// the geometry and kinematics above, split into normal and tangential parts.
template <class T>
struct ContactState {
  Vec3<T> n;          // unit normal, j -> i
  T overlap;          // m
  T r_eff;            // m, R*
  T sqrt_m_eff;       // sqrt(kg), sqrt(m*)
  T v_n;              // m/s, v_rel . n (negative while approaching)
  Vec3<T> v_t;        // m/s, v_rel - v_n n
  Vec3<T> w_rel;      // rad/s
  T inv_inertia_sum;  // 1/(kg m^2)
  T step_s;           // s, the step the forces act over (what the rolling torque may stop within)
  T elapsed_s;        // s, since the contact's last evaluation (what its tangential spring grows over)
};

// The two times a force evaluation needs: the step its forces act over, and
// the time since the last evaluation, over which the tangential springs
// grow. They are the same within a run; the first evaluation of a scene
// follows no step (elapsed 0: the springs keep the history they were given).
template <class T>
struct ContactClock {
  T step_s;
  T elapsed_s;
  static ContactClock step(T dt_s) { return {dt_s, dt_s}; }
  static ContactClock first_evaluation(T dt_s) { return {dt_s, T(0)}; }
};

template <class T>
struct ContactResult {
  Vec3<T> force_i;   // N
  Vec3<T> torque_i;  // N m about the centre of i
  Vec3<T> torque_j;  // N m about the centre of j
};

}  // namespace mixstress
