#pragma once
// Rotation of an axisymmetric rigid body (the rod, a sphero-cylinder: body z
// is its axis, principal moments I_axial about z and I_perp about x and y)
// inside the velocity-Verlet step of the translation (integrate.hpp): half
// kick of the lab angular momentum L by the lab torque, free-rotation drift
// of the orientation over dt, forces, the other half kick.
//
// The drift is the EXACT free rotor, not NO_SQUISH (Miller et al. 2002): for
// an axisymmetric body L is fixed in the lab and L_axial = L.n (n the lab
// axis) is constant, and the motion is a precession about L at rate
// |L|/I_perp composed with a spin about the body axis at rate
// (1/I_axial - 1/I_perp) L_axial:
//   q(t) = exp(t |L|/I_perp, L/|L|) q(0) exp(t (1/I_axial - 1/I_perp) L_axial, e_z)
// (the lab angular velocity is then L/I_perp + (1/I_axial - 1/I_perp) L_axial n,
// i.e. omega = R diag(1/I) R^T L). It is exact for any dt (the splitting
// error is only that of kick-drift-kick, second order, symplectic), time
// reversible (the drift with -L is the inverse: both factors conjugate),
// and costs two sincos; NO_SQUISH's five sequential axis rotations cost
// five and are only second-order accurate for the free rotor. The two
// factors are unit quaternions, but their rounded sin and cos are not:
// without renormalising, |q| drifted by ~2e-17 per step, linearly (2e-12
// after 1e5 steps, 2e-11 after 1e6; rotate() assumes |q| = 1), so the
// drift renormalises, one more sqrt. What remains is the rounding of L.n,
// hence of the energy: 3.4e-13 of it after 1e5 steps
// (tests/test_rigid_rotation.cpp). Exact only for an axisymmetric body; an
// asymmetric one would need NO_SQUISH (or Jacobi elliptic functions).
//
// State: q (body -> lab) and the lab L, which a torque-free drift leaves
// bitwise unchanged and a kick changes by exactly dt/2 torque. The lab
// angular velocity the contact law needs is derived from them after each
// update. With I_axial == I_perp (an oriented sphere) the spin factor is the
// identity and the drift is the rotation by omega dt about omega; the kick
// is the sphere's omega += dt/2 torque / I (to rounding).
#include <cmath>
#include <cstdint>

#include "quaternion.hpp"
#include "sin_cos.hpp"
#include "vec3.hpp"

namespace mixstress {

// The rod's axis (body z) in the lab frame.
template <class T>
MIXSTRESS_INLINE Vec3<T> body_axis(Quat<T> q) {
  return rotate(q, Vec3<T>{T(0), T(0), T(1)});
}

// omega = R diag(1/I) R^T L: 1/I_perp on the whole of L, plus the axial
// difference on its axial part (exactly 0 for I_axial == I_perp).
template <class T>
MIXSTRESS_INLINE Vec3<T> lab_angular_velocity(Quat<T> q, Vec3<T> angular_momentum, T inv_inertia_axial, T inv_inertia_perp) {
  const Vec3<T> n = body_axis(q);
  return inv_inertia_perp * angular_momentum + ((inv_inertia_axial - inv_inertia_perp) * dot(angular_momentum, n)) * n;
}

// The inverse, L = R diag(I) R^T omega (to set up L from a given spin).
template <class T>
MIXSTRESS_INLINE Vec3<T> lab_angular_momentum(Quat<T> q, Vec3<T> angular_velocity, T inv_inertia_axial, T inv_inertia_perp) {
  const Vec3<T> n = body_axis(q);
  const T i_axial = T(1) / inv_inertia_axial, i_perp = T(1) / inv_inertia_perp;
  return i_perp * angular_velocity + ((i_axial - i_perp) * dot(angular_velocity, n)) * n;
}

// Kinetic energy of the rotation (J): L.omega / 2.
template <class T>
MIXSTRESS_INLINE T rotational_energy(Quat<T> q, Vec3<T> angular_momentum, T inv_inertia_axial, T inv_inertia_perp) {
  return T(0.5) * dot(angular_momentum, lab_angular_velocity(q, angular_momentum, inv_inertia_axial, inv_inertia_perp));
}

// Half kick: L is the conserved quantity, so the torque adds to it directly
// (the sphere's kick in terms of L).
template <class T>
MIXSTRESS_INLINE Vec3<T> angular_kick(Vec3<T> angular_momentum, Vec3<T> torque, T half_dt) {
  return angular_momentum + half_dt * torque;
}

// The exact free rotation of q over dt with lab angular momentum L (see the
// top of the file), renormalised. Its sines and cosines by sin_cos (which
// vectorises).
template <class T>
MIXSTRESS_INLINE Quat<T> free_rotation_drift(Quat<T> q, Vec3<T> angular_momentum, T inv_inertia_axial, T inv_inertia_perp, T dt) {
  const T l = norm(angular_momentum);
  const T half_precession = (T(0.5) * dt * inv_inertia_perp) * l;  // rad, half the angle about L
  const SinCos<T> p = sin_cos(half_precession);
  // sin(angle/2) L/|L|; at L = 0 the limit of sin(x)/|L| (no rotation,
  // and no 0/0).
  const T s = l > T(0) ? p.sin / (l > T(0) ? l : T(1)) : T(0.5) * dt * inv_inertia_perp;
  const Quat<T> precession{p.cos, s * angular_momentum.x, s * angular_momentum.y, s * angular_momentum.z};
  const T half_spin = (T(0.5) * dt * (inv_inertia_axial - inv_inertia_perp)) * dot(angular_momentum, body_axis(q));
  const SinCos<T> h = sin_cos(half_spin);
  const Quat<T> spin{h.cos, T(0), T(0), h.sin};  // about body z: right factor
  return normalized(precession * q * spin);
}

// Flat arrays of the rotational state of oriented particles, what the
// range functions receive (the host drives the threads over blocks).
template <class T>
struct RotationView {
  Quat<T>* __restrict orientation;        // body -> lab
  Vec3<T>* __restrict angular_momentum;   // kg m^2/s, lab frame: the state
  Vec3<T>* __restrict angular_velocity;   // rad/s, lab frame: derived, for the contact law
  const Vec3<T>* __restrict torque;       // N m, lab frame, about the centre
  const T* __restrict inv_inertia_axial;  // 1/(kg m^2), about the body z axis
  const T* __restrict inv_inertia_perp;   // 1/(kg m^2), about body x and y
};

// Opening half kick and drift of particle i; omega is left at the half
// step, as the sphere's, for the force pass.
template <class T>
MIXSTRESS_INLINE void rotation_kick_drift_one(const RotationView<T>& p, std::int64_t i, T dt) {
  const T ia = p.inv_inertia_axial[i], ip = p.inv_inertia_perp[i];
  const Vec3<T> L = angular_kick(load_vec(p.angular_momentum, i), load_vec(p.torque, i), T(0.5) * dt);
  const Quat<T> q = free_rotation_drift(p.orientation[i], L, ia, ip, dt);
  p.orientation[i] = q;
  store_vec(p.angular_momentum, i, L);
  store_vec(p.angular_velocity, i, lab_angular_velocity(q, L, ia, ip));
}

// Closing half kick of particle i with its complete torque.
template <class T>
MIXSTRESS_INLINE void rotation_kick_one(const RotationView<T>& p, std::int64_t i, T half_dt) {
  const Vec3<T> L = angular_kick(load_vec(p.angular_momentum, i), load_vec(p.torque, i), half_dt);
  store_vec(p.angular_momentum, i, L);
  store_vec(p.angular_velocity, i, lab_angular_velocity(p.orientation[i], L, p.inv_inertia_axial[i], p.inv_inertia_perp[i]));
}

// The particles [first, last): per-particle updates only, so any split over
// threads gives the same bits if its bounds are multiples of 8 (the host's
// blocks of kPairBlock, as for the spheres' kick): GCC vectorises the loop
// and contracts its a*b+c into FMAs otherwise in the vector body than in
// the remainder (an ulp of omega, tests/test_rigid_rotation.cpp).
template <class T>
void rotation_kick_drift_range(const RotationView<T>& p, std::int64_t first, std::int64_t last, T dt) {
  for (std::int64_t i = first; i < last; ++i) rotation_kick_drift_one(p, i, dt);
}
template <class T>
void rotation_kick_range(const RotationView<T>& p, std::int64_t first, std::int64_t last, T half_dt) {
  for (std::int64_t i = first; i < last; ++i) rotation_kick_one(p, i, half_dt);
}

// Effective mass of an axisymmetric body (lab axis n) for an impulse J
// along the unit vector j at branch b from the centre: the point's velocity
// along j changes by J/m + J w.I^-1 w, w = b x j, so
//   1/m_eff = 1/m + |w|^2/I_perp + (1/I_axial - 1/I_perp) (w.n)^2.
template <class T>
inline T effective_contact_mass(T mass, T inertia_axial, T inertia_perp, Vec3<T> axis, Vec3<T> branch, Vec3<T> direction) {
  const Vec3<T> w = cross(branch, direction);
  const T w_axial = dot(w, axis);
  return T(1) / (T(1) / mass + norm2(w) / inertia_perp + (T(1) / inertia_axial - T(1) / inertia_perp) * w_axial * w_axial);
}
// The same for a force normal to the axis whose line passes at lever_arm l
// from the centre (w normal to the axis): 1/m_eff = 1/m + l^2/I_perp.
template <class T>
inline T effective_contact_mass(T mass, T inertia_perp, T lever_arm) {
  return T(1) / (T(1) / mass + lever_arm * lever_arm / inertia_perp);
}

// The smallest effective masses of a sphero-cylinder (half length a, cap
// radius r; moments from capsule_inertia, kernels/capsule_geometry.hpp;
// I_perp >= I_axial for every a), which set its time step.
// Normal forces pass through the axis segment (cylinder) or a cap's centre,
// so w = (lever along the axis) x j is normal to the axis and |w| <= a: the
// end of the cylinder, m_eff = m/4 for a slender rod (I_perp = m a^2/3),
// m for a sphere (a = 0).
template <class T>
inline T rod_normal_contact_mass(T mass, T inertia_perp, T half_length) {
  return effective_contact_mass(mass, inertia_perp, half_length);
}
// Tangential forces (friction) act at the contact point b. At the cap point
// at angle theta from the axis, j along the circle of latitude is tangent
// and normal to b, which gives the largest w.I^-1 w there: |w|^2 = |b|^2 =
// a^2 + r^2 + 2 a r cos(theta), w.n = r sin(theta) (on the cylinder |b| is
// largest at its end, theta = pi/2). So with A = (a^2 + r^2)/I_perp,
// B = 2 a r/I_perp, C = r^2 (1/I_axial - 1/I_perp) >= 0,
//   1/m_eff - 1/m = max over theta of A + B cos(theta) + C sin^2(theta),
// at cos(theta) = B/(2C) if that is below 1 (the rim side: a slender rod
// twisted and tumbled at once, m/6 for a thin cylinder), else at the tip
// (theta = 0: (a + r)^2/I_perp). A sphere: 2m/7.
template <class T>
inline T rod_tangential_contact_mass(T mass, T inertia_axial, T inertia_perp, T half_length, T radius) {
  const T a = half_length, r = radius;
  const T A = (a * a + r * r) / inertia_perp, B = T(2) * a * r / inertia_perp;
  const T C = r * r * (T(1) / inertia_axial - T(1) / inertia_perp);
  const T worst = B < T(2) * C ? A + B * B / (T(4) * C) + C : A + B;
  return T(1) / (T(1) / mass + worst);
}

}  // namespace mixstress
