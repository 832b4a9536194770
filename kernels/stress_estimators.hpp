#pragma once
// The contact-stress estimators of a measurement cell besides the full
// Love-Weber sum f (x) l (docs/measurement.md, "stress estimators"):
//  - normal-only: f_n (x) l, f_n = (f . n) n the normal part of the force;
//  - per-face, the method's sigma_ii = (1/V) sum F_ii r_p: each contact is
//    given to the face of the particle its normal points through most, the
//    largest |n . e_q| in the cells' (r, theta, z) basis (ties to the first
//    of r, theta, z), and adds its normal force's component along e_q times
//    the branch's (f_n . e_q)(l . e_q) to sigma_qq only; the two faces of a
//    direction are both summed, so a contact whose normal lies along an axis
//    adds exactly what the full sum adds to that diagonal entry.
// Sums per particle on sampling steps only (a diagnostic, like f (x) l).
#include <cmath>

#include "vec3.hpp"

namespace mixstress {

template <class T>
struct StressAlternatives {
  Mat3<T> normal{};  // N m: sum f_n (x) l (lab x, y, z)
  T face[3] = {};    // N m: per-face sums for sigma_rr, sigma_theta_theta, sigma_zz
};

// The cells' basis: e_r = (c, s, 0), e_theta = (-s, c, 0), e_z at the lab
// angle of the sectors' centre line.
template <class T>
struct FaceBasis {
  T c = 1, s = 0;
};

// One contact's force f on the particle and branch l (centre to contact point).
template <class T>
MIXSTRESS_INLINE void add_contact_alternatives(StressAlternatives<T>& a, Vec3<T> f, Vec3<T> l, FaceBasis<T> basis) {
  const T length = std::sqrt(norm2(l));
  if (!(length > T(0))) return;
  const Vec3<T> n = l * (T(1) / length);
  const T fn = dot(f, n);
  add_outer(a.normal, n * fn, l);
  const T b[3] = {basis.c * n.x + basis.s * n.y, -basis.s * n.x + basis.c * n.y, n.z};
  int face = 0;
  for (int q = 1; q < 3; ++q)
    if (std::abs(b[q]) > std::abs(b[face])) face = q;
  a.face[face] += fn * length * b[face] * b[face];
}

}  // namespace mixstress
