#pragma once
// What the rods' pair and wall passes share (kernels/rod_pair_pass.hpp,
// kernels/rod_wall_pass.hpp): the springs of a contact's two slots, and one
// contact point evaluated by the model.
//
// Stored spring: each slot keeps w_k xi_k (its weight times its spring),
// so that the sum over the slots is the pair's total spring force / k_t
// whatever the weights were when it was stored. While the set of touching
// slots is unchanged, slot k's spring is the stored value / w_k (the
// weights vary slowly with the overlap interval; the total is kept as it
// varies); when the set changes (a point begins or ends, one <-> two
// points, a point changes slot), carry_slot_history gives every touching
// slot the stored total / the new sum of weights. A slot that does not
// touch holds nothing. With one point of weight 1 (a sphere, a = 0) this is
// the sphere's history to the bit.
#include "capsule_geometry.hpp"
#include "contact_model.hpp"

namespace mixstress {

// h: the stored w xi of the two slots (in), the springs to evaluate (out);
// was[k]: slot k touched at the last evaluation; w_new[k]: the weight of
// slot k now, 0 if it does not touch.
template <class T>
MIXSTRESS_INLINE void springs_from_stored(const bool was[2], const T w_new[2], Vec3<T> h[2]) {
  const T w_old[2] = {was[0] ? T(1) : T(0), was[1] ? T(1) : T(0)};
  if (was[0] == (w_new[0] > T(0)) && was[1] == (w_new[1] > T(0))) {
    for (int k = 0; k < 2; ++k) h[k] = w_new[k] > T(0) ? (T(1) / w_new[k]) * h[k] : Vec3<T>{0, 0, 0};
    return;
  }
  carry_slot_history(w_old, w_new, h);
}

// The kinematics of a contact point of particle i (velocity v, angular
// velocity w, branch b_i) against a partner moving with v_j, w_j (branch
// b_j) or, for a wall, a surface velocity v_j with w_j the wall's rate.
template <class T>
MIXSTRESS_INLINE ContactKinematics<T> point_kinematics(Vec3<T> vi, Vec3<T> wi, Vec3<T> bi, Vec3<T> v_partner_point, Vec3<T> w_partner,
                                                       T inv_mass_sum, T r_eff, T inv_inertia_sum) {
  ContactKinematics<T> k;
  k.v_rel = (vi + cross(wi, bi)) - v_partner_point;
  k.w_rel = wi - w_partner;
  k.sqrt_m_eff = T(1) / std::sqrt(inv_mass_sum);
  k.r_eff = r_eff;
  k.inv_inertia_sum = inv_inertia_sum;
  return k;
}

}  // namespace mixstress
