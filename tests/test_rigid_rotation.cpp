// The rotation integrator of axisymmetric bodies (kernels/rigid_rotation.hpp)
// against closed forms: the torque-free precession and spin rates of the
// Euler equations, exact conservation of L and bounded energy, linear growth
// of L under a constant torque, the sphere's kick and drift at I_axial =
// I_perp, time reversibility and second-order convergence with an
// orientation-dependent torque (heavy symmetric top). The rod's moments and
// contact masses: tests/test_rod_inertia.cpp. The drift's sine and cosine
// (kernels/sin_cos.hpp) against libm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <algorithm>
#include <vector>

#include "../kernels/integrate.hpp"
#include "../kernels/rigid_rotation.hpp"

namespace mixstress {
namespace {

Quat<double> axis_angle(Vec3<double> axis, double angle_rad) {
  const Vec3<double> u = (1 / norm(axis)) * axis;
  const double s = std::sin(angle_rad / 2);
  return {std::cos(angle_rad / 2), s * u.x, s * u.y, s * u.z};
}
Quat<double> conj(Quat<double> q) { return {q.w, -q.x, -q.y, -q.z}; }
double quat_norm(Quat<double> q) { return std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z); }
// Distance of two orientations (q and -q are the same rotation).
double quat_distance(Quat<double> a, Quat<double> b) {
  const double d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  const double s = d < 0 ? -1 : 1;
  const double dw = a.w - s * b.w, dx = a.x - s * b.x, dy = a.y - s * b.y, dz = a.z - s * b.z;
  return std::sqrt(dw * dw + dx * dx + dy * dy + dz * dz);
}
double angle_between(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

// One oriented body with its arrays, driven as the host would: opening
// kick and drift, torque at the new orientation, closing kick.
struct Body {
  Quat<double> q;
  Vec3<double> L, omega{}, torque{};
  double inv_axial, inv_perp;
  RotationView<double> view() { return {&q, &L, &omega, &torque, &inv_axial, &inv_perp}; }
  template <class Torque>
  void step(double dt, Torque&& torque_of) {
    rotation_kick_drift_range(view(), 0, 1, dt);
    torque = torque_of(q);
    rotation_kick_range(view(), 0, 1, 0.5 * dt);
  }
};
const auto no_torque = [](Quat<double>) { return Vec3<double>{0, 0, 0}; };

// Heavy symmetric top: potential k n_z, torque -k n x z (zero z component,
// zero along n, so L_z and L.n are conserved).
constexpr double kTop = 3;  // N m
Vec3<double> top_torque(Quat<double> q) { return -kTop * cross(body_axis(q), Vec3<double>{0, 0, 1}); }
double top_energy(const Body& b) { return rotational_energy(b.q, b.L, b.inv_axial, b.inv_perp) + kTop * body_axis(b.q).z; }

// A rod-like body (I_axial < I_perp) with its axis 50 degrees off L.
Body tilted_rod() {
  Body b;
  b.inv_axial = 1 / 0.5;
  b.inv_perp = 1 / 2.0;
  b.q = axis_angle({1, 0.3, 0}, 50 * M_PI / 180) * axis_angle({0, 0, 1}, 0.4);
  b.L = {0.2, -0.1, 3.0};
  b.omega = lab_angular_velocity(b.q, b.L, b.inv_axial, b.inv_perp);
  return b;
}

// Torque free, the axis precesses about L at |L|/I_perp and the body-frame
// angular velocity turns about the body axis at (I_axial - I_perp)/I_perp
// omega_3 (Euler's equations); over 100 precession periods both rates to
// 1e-9, and the axis where Rodrigues' formula puts it to 1e-9.
TEST(RigidRotation, TorqueFreePrecessionAndSpinAtTheEulerRates) {
  Body b = tilted_rod();
  const double Lm = norm(b.L), precession_rate = Lm * b.inv_perp;
  const Vec3<double> u = (1 / Lm) * b.L, n0 = body_axis(b.q);
  const double L3 = dot(b.L, n0), omega3 = L3 * b.inv_axial;
  const double spin_rate = (1 / b.inv_axial - 1 / b.inv_perp) * b.inv_perp * omega3;
  // Two fixed unit vectors spanning the plane normal to L.
  const Vec3<double> e1 = (1 / norm(cross(u, {1, 0, 0}))) * cross(u, {1, 0, 0}), e2 = cross(u, e1);
  auto axis_phase = [&] {
    const Vec3<double> n = body_axis(b.q);
    return std::atan2(dot(n, e2), dot(n, e1));
  };
  auto spin_phase = [&] {
    const Vec3<double> w = rotate(conj(b.q), b.omega);  // body frame
    return std::atan2(w.y, w.x);
  };
  const double dt = 0.01, t_end = 100 * 2 * M_PI / precession_rate;
  const int steps = static_cast<int>(t_end / dt);
  double axis_turned = 0, spin_turned = 0, a_prev = axis_phase(), s_prev = spin_phase();
  for (int k = 0; k < steps; ++k) {
    b.step(dt, no_torque);
    const double a = axis_phase(), s = spin_phase();
    axis_turned += angle_between(a, a_prev);
    spin_turned += angle_between(s, s_prev);
    a_prev = a;
    s_prev = s;
  }
  const double t = steps * dt;
  std::printf("precession %.15g rad/s (|L|/I_perp %.15g), spin %.15g rad/s (Euler %.15g), %d steps\n", axis_turned / t, precession_rate,
              spin_turned / t, spin_rate, steps);
  EXPECT_NEAR(axis_turned / t, precession_rate, 1e-9 * precession_rate);
  EXPECT_NEAR(spin_turned / t, spin_rate, 1e-9 * std::fabs(spin_rate));
  const double phi = precession_rate * t;  // Rodrigues: n0 turned by phi about u
  const Vec3<double> n_expected = std::cos(phi) * n0 + std::sin(phi) * cross(u, n0) + ((1 - std::cos(phi)) * dot(u, n0)) * u;
  EXPECT_LT(norm(body_axis(b.q) - n_expected), 1e-9);
}

// omega = R diag(1/I) R^T L is the rate of the orientation (a central
// difference of the free drift, to 1e-8), L.omega/2 the body-frame
// L_perp^2/(2 I_perp) + L_3^2/(2 I_axial), and lab_angular_momentum the
// inverse.
TEST(RigidRotation, AngularVelocityIsTheRateOfTheOrientation) {
  const Body b = tilted_rod();
  const double h = 1e-5;
  const Quat<double> ahead = free_rotation_drift(b.q, b.L, b.inv_axial, b.inv_perp, h);
  const Quat<double> behind = free_rotation_drift(b.q, b.L, b.inv_axial, b.inv_perp, -h);
  const Quat<double> turn = ahead * conj(behind);  // lab rotation over 2h
  const Vec3<double> v{turn.x, turn.y, turn.z};
  const Vec3<double> rate = (2 * std::atan2(norm(v), turn.w) / norm(v) / (2 * h)) * v;
  const Vec3<double> omega = lab_angular_velocity(b.q, b.L, b.inv_axial, b.inv_perp);
  EXPECT_LT(norm(rate - omega), 1e-8 * norm(omega));
  const Vec3<double> Lb = rotate(conj(b.q), b.L);  // body frame
  const double E = 0.5 * (Lb.x * Lb.x + Lb.y * Lb.y) * b.inv_perp + 0.5 * Lb.z * Lb.z * b.inv_axial;
  EXPECT_NEAR(rotational_energy(b.q, b.L, b.inv_axial, b.inv_perp), E, 1e-15 * E);
  EXPECT_LT(norm(lab_angular_momentum(b.q, omega, b.inv_axial, b.inv_perp) - b.L), 1e-15 * norm(b.L));
}

// Float stores use the same kernel: 1e4 free steps keep |q| = 1 to 1e-6,
// L bitwise, and the axis where the precession puts it to 1e-4.
TEST(RigidRotation, FloatKeepsTheNormAndTheRate) {
  Quat<float> q = normalized(Quat<float>{0.9f, 0.4f, 0.1f, 0.0f});
  Vec3<float> L{0.2f, -0.1f, 3.0f}, omega{}, torque{};
  float ia = 2.0f, ip = 0.5f;
  const RotationView<float> v{&q, &L, &omega, &torque, &ia, &ip};
  const Vec3<float> L0 = L, n0 = body_axis(q);
  const float dt = 1e-3f;
  float worst_norm = 0;
  for (int k = 0; k < 10000; ++k) {
    rotation_kick_drift_range(v, 0, 1, dt);
    rotation_kick_range(v, 0, 1, 0.5f * dt);
    worst_norm = std::max(worst_norm, std::fabs(std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z) - 1.0f));
  }
  EXPECT_TRUE(L == L0);
  EXPECT_LT(worst_norm, 1e-6f);
  // The axis turned about L by |L| t / I_perp (Rodrigues, in double).
  const Vec3<double> u = (1 / norm(cast<double>(L))) * cast<double>(L), a0 = cast<double>(n0);
  const double phi = norm(cast<double>(L)) * ip * 10000 * double(dt);
  const Vec3<double> expected = std::cos(phi) * a0 + std::sin(phi) * cross(u, a0) + ((1 - std::cos(phi)) * dot(u, a0)) * u;
  EXPECT_LT(norm(cast<double>(body_axis(q)) - expected), 1e-4);
}

// 1e5 torque-free steps: L is bitwise the initial one (the drift does not
// touch it, the kicks add zero), the energy stays to 1e-12 of its value
// (rounding of L.n: 3.4e-13 measured, no O(dt^2) error since the drift is
// exact) and |q| = 1 to 1e-14 at every step.
TEST(RigidRotation, FreeRotationConservesEnergyAndAngularMomentum) {
  Body b = tilted_rod();
  const Vec3<double> L0 = b.L;
  const double E0 = rotational_energy(b.q, b.L, b.inv_axial, b.inv_perp);
  double worst_energy = 0, worst_norm = 0;
  for (int k = 0; k < 100000; ++k) {
    b.step(0.05, no_torque);
    worst_energy = std::max(worst_energy, std::fabs(rotational_energy(b.q, b.L, b.inv_axial, b.inv_perp) - E0) / E0);
    worst_norm = std::max(worst_norm, std::fabs(quat_norm(b.q) - 1));
  }
  std::printf("1e5 free steps: |dE|/E <= %.3g, ||q| - 1| <= %.3g\n", worst_energy, worst_norm);
  EXPECT_TRUE(b.L == L0);
  EXPECT_LT(worst_energy, 1e-12);
  EXPECT_LT(worst_norm, 1e-14);
}

// A constant lab torque: L(t) = L0 + torque t, whatever the rotation.
TEST(RigidRotation, ConstantTorqueGrowsAngularMomentumLinearly) {
  Body b = tilted_rod();
  const Vec3<double> L0 = b.L, tq{0.7, -1.1, 0.4};
  b.torque = tq;
  const double dt = 1e-3;
  const int steps = 5000;
  for (int k = 0; k < steps; ++k) b.step(dt, [&](Quat<double>) { return tq; });
  const Vec3<double> expected = L0 + (steps * dt) * tq;
  EXPECT_LT(norm(b.L - expected), 1e-12 * norm(expected));
  EXPECT_LT(norm(b.omega - lab_angular_velocity(b.q, b.L, b.inv_axial, b.inv_perp)), 1e-15 * norm(b.omega));
}

// I_axial == I_perp: the angular velocity is the sphere's (kick_one with the
// same torques, 1e-12) and each drift is the rotation by omega dt about
// omega (1e-12).
TEST(RigidRotation, EqualMomentsGiveTheSpheresKickAndDrift) {
  const double inv_i = 1 / 0.37, dt = 1e-3;
  ParticleStore<double> sphere;
  sphere.push_back({.angular_velocity = {4, -2, 7}, .inv_mass = 1, .inv_inertia = inv_i});
  Body b;
  b.inv_axial = b.inv_perp = inv_i;
  b.q = axis_angle({0.2, 1, -0.5}, 1.1);
  b.omega = sphere.angular_velocity[0];
  b.L = lab_angular_momentum(b.q, b.omega, b.inv_axial, b.inv_perp);
  const ParticleView<double> p = view(sphere);
  auto torque_at = [](int k) { return Vec3<double>{std::sin(0.01 * k), 0.5 * std::cos(0.013 * k), -0.3}; };
  b.torque = torque_at(0);
  double worst_omega = 0, worst_drift = 0;
  for (int k = 0; k < 2000; ++k) {
    kick_one(p, 0, 0.5 * dt, Vec3<double>{0, 0, 0}, Vec3<double>{0, 0, 0}, torque_at(k));
    const Quat<double> expected = axis_angle(sphere.angular_velocity[0], norm(sphere.angular_velocity[0]) * dt) * b.q;
    b.step(dt, [&](Quat<double>) { return torque_at(k + 1); });
    worst_drift = std::max(worst_drift, quat_distance(b.q, expected));
    kick_one(p, 0, 0.5 * dt, Vec3<double>{0, 0, 0}, Vec3<double>{0, 0, 0}, torque_at(k + 1));
    worst_omega = std::max(worst_omega, norm(b.omega - sphere.angular_velocity[0]) / norm(sphere.angular_velocity[0]));
  }
  std::printf("equal moments: omega to %.3g (relative), drift to %.3g\n", worst_omega, worst_drift);
  EXPECT_LT(worst_omega, 1e-12);
  EXPECT_LT(worst_drift, 1e-12);
}

// Heavy top, 1e4 steps forward, L negated, 1e4 steps back: the initial q and
// -L to 1e-12.
TEST(RigidRotation, TimeReversible) {
  Body b = tilted_rod();
  const Body start = b;
  b.torque = top_torque(b.q);
  const double dt = 2e-3;
  for (int k = 0; k < 10000; ++k) b.step(dt, top_torque);
  EXPECT_GT(quat_distance(b.q, start.q), 0.1);  // it went somewhere
  b.L = -b.L;
  for (int k = 0; k < 10000; ++k) b.step(dt, top_torque);
  std::printf("back after 1e4 + 1e4 steps: q to %.3g, L to %.3g\n", quat_distance(b.q, start.q), norm(b.L + start.L));
  EXPECT_LT(quat_distance(b.q, start.q), 1e-12);
  EXPECT_LT(norm(b.L + start.L), 1e-12 * norm(start.L));
}

// The heavy top's invariants: L_z bitwise (the torque has no z component),
// L.n to rounding (the torque is normal to n), and the energy bounded at
// O(dt^2) (symplectic: no drift over 2e5 steps).
TEST(RigidRotation, HeavyTopKeepsItsInvariants) {
  Body b = tilted_rod();
  b.torque = top_torque(b.q);
  const double Lz = b.L.z, L3 = dot(b.L, body_axis(b.q)), E0 = top_energy(b);
  double worst_energy_early = 0, worst_energy_late = 0, worst_L3 = 0;
  for (int k = 0; k < 200000; ++k) {
    b.step(2e-3, top_torque);
    const double dE = std::fabs(top_energy(b) - E0) / std::fabs(E0);
    (k < 100000 ? worst_energy_early : worst_energy_late) = std::max(k < 100000 ? worst_energy_early : worst_energy_late, dE);
    worst_L3 = std::max(worst_L3, std::fabs(dot(b.L, body_axis(b.q)) - L3));
  }
  std::printf("heavy top: |dE|/E <= %.3g (first half) %.3g (second), |d L.n| <= %.3g\n", worst_energy_early, worst_energy_late, worst_L3);
  EXPECT_EQ(b.L.z, Lz);
  EXPECT_LT(worst_L3, 1e-11);
  EXPECT_LT(worst_energy_late, 1e-4);
  EXPECT_LT(worst_energy_late, 1.5 * worst_energy_early);  // bounded, not growing
}

// Second order: the heavy top's state at t = 5 s with dt halved three
// times, against dt/64: each halving divides the error by ~4.
TEST(RigidRotation, SecondOrderWithAnOrientationDependentTorque) {
  auto run = [](int steps) {
    Body b = tilted_rod();
    b.torque = top_torque(b.q);
    for (int k = 0; k < steps; ++k) b.step(5.0 / steps, top_torque);
    return b;
  };
  const Body ref = run(200 * 64);
  std::vector<double> err;
  for (int steps : {200, 400, 800, 1600}) {
    const Body b = run(steps);
    err.push_back(quat_distance(b.q, ref.q) + norm(b.L - ref.L) / norm(ref.L));
  }
  for (std::size_t k = 0; k + 1 < err.size(); ++k) {
    std::printf("dt = 5/%d s: error %.4g, ratio to dt/2 %.4f\n", 200 << k, err[k], err[k] / err[k + 1]);
    EXPECT_GT(err[k] / err[k + 1], 3.6) << k;
    EXPECT_LT(err[k] / err[k + 1], 4.4) << k;
  }
  EXPECT_GT(err[0], 1e-6);  // the torque mattered: not a free drift
}

// The host splits [0, n) into blocks whose bounds are multiples of 8 (as
// for the spheres' kick: kPairBlock), a different split for each thread
// count: every split gives the same bits, a partial last group included.
// (Single-particle ranges need not: the compilers vectorise the loop and
// contract its a*b+c otherwise than in a lone call, GCC 12 by an ulp.) A
// body at rest (L = 0) stays put and finite.
TEST(RigidRotation, RangeSplitsGiveTheSameBitsAndRestIsFinite) {
  const int n = 21;
  std::vector<Quat<double>> q0(n);
  std::vector<Vec3<double>> L0(n), torque(n);
  std::vector<double> ia(n), ip(n);
  for (int i = 0; i < n; ++i) {
    q0[i] = axis_angle({1.0 + i, -0.5, 0.3 * i}, 0.2 + 0.7 * i);
    L0[i] = i == 2 ? Vec3<double>{0, 0, 0} : Vec3<double>{0.3 * i, 1.0 - 0.2 * i, 0.5};
    torque[i] = i == 2 ? Vec3<double>{0, 0, 0} : Vec3<double>{0.1, 0.2 * i, -0.3};
    ia[i] = 2.0 + i;
    ip[i] = 0.5 + 0.1 * i;
  }
  struct State {
    std::vector<Quat<double>> q;
    std::vector<Vec3<double>> L, omega;
  };
  auto run = [&](const std::vector<int>& bounds) {
    State s{q0, L0, std::vector<Vec3<double>>(n)};
    const RotationView<double> v{s.q.data(), s.L.data(), s.omega.data(), torque.data(), ia.data(), ip.data()};
    for (int step = 0; step < 3; ++step)
      for (std::size_t b = 0; b + 1 < bounds.size(); ++b) {
        rotation_kick_drift_range(v, bounds[b], bounds[b + 1], 1e-2);
        rotation_kick_range(v, bounds[b], bounds[b + 1], 0.5e-2);
      }
    return s;
  };
  const State whole = run({0, n});
  for (const std::vector<int>& bounds : {std::vector<int>{0, 8, 16, n}, std::vector<int>{0, 16, n}, std::vector<int>{0, 8, n}}) {
    const State split = run(bounds);
    EXPECT_EQ(std::memcmp(whole.q.data(), split.q.data(), n * sizeof(whole.q[0])), 0) << bounds.size() - 1 << " blocks";
    EXPECT_EQ(std::memcmp(whole.L.data(), split.L.data(), n * sizeof(whole.L[0])), 0) << bounds.size() - 1 << " blocks";
    EXPECT_EQ(std::memcmp(whole.omega.data(), split.omega.data(), n * sizeof(whole.omega[0])), 0) << bounds.size() - 1 << " blocks";
  }
  EXPECT_LT(quat_distance(whole.q[2], q0[2]), 1e-15);
  EXPECT_TRUE(whole.omega[2] == (Vec3<double>{0, 0, 0}));
  for (int i = 0; i < n; ++i) {
    EXPECT_TRUE(i == 2 || quat_distance(whole.q[i], q0[i]) > 1e-4) << i;  // the others turned
  }
}

// sin_cos against libm within 2 ulp (and, near a zero, 2 ulp of 1): small
// angles (a step's), every quadrant, and up to 1e6 rad, both signs;
// exactly 0 and 1 at 0.
TEST(SinCos, WithinTwoUlpOfLibm) {
  const SinCos<double> zero = sin_cos(0.0);
  EXPECT_EQ(zero.sin, 0.0);
  EXPECT_EQ(zero.cos, 1.0);
  std::vector<double> xs;
  for (double x = 1e-12; x < 1e6; x *= 1.0137) xs.push_back(x);
  for (int k = -40; k <= 40; ++k)
    for (double d : {-1e-9, 0.0, 1e-9, 0.3, 0.785, 0.786}) xs.push_back(k * M_PI / 4 + d);
  double worst = 0;
  for (double x0 : xs)
    for (double x : {x0, -x0}) {
      const SinCos<double> sc = sin_cos(x);
      const double es = std::abs(sc.sin - std::sin(x)) / std::max(std::abs(std::sin(x)), std::numeric_limits<double>::min());
      const double ec = std::abs(sc.cos - std::cos(x)) / std::max(std::abs(std::cos(x)), std::numeric_limits<double>::min());
      // Relative to the value, or to 1 where the value is near a zero (the
      // reduction's absolute error, x eps / 2^20 at most, dominates there).
      const double ulp = std::numeric_limits<double>::epsilon();
      const double err_s = std::min(es, std::abs(sc.sin - std::sin(x))), err_c = std::min(ec, std::abs(sc.cos - std::cos(x)));
      EXPECT_LE(err_s, 2 * ulp) << "sin " << x;
      EXPECT_LE(err_c, 2 * ulp) << "cos " << x;
      worst = std::max({worst, err_s, err_c});
    }
  std::printf("sin_cos: %zu angles, largest error %.3g ulp\n", 2 * xs.size(), worst / std::numeric_limits<double>::epsilon());
}

}  // namespace
}  // namespace mixstress
