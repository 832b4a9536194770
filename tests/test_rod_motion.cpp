// Rods in motion against closed forms (host/rod_simulation.hpp, issue 23):
// a rod rolling about its own axis on a plane, and reaching rolling from
// sliding at v0 / (1 + I_axial / (m r^2)); an elastic gas of rods of aspect
// ratio 3 that keeps its energy in a box and, in free space, its linear and
// angular momentum to rounding.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "host/rod_simulation.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

const Quat<double> kAlongY{std::sqrt(0.5), -std::sqrt(0.5), 0, 0};  // body z (the axis) along lab y
const double kG = 9.81;

template <class Model>
RodSimulation<double, Model> make_rods(const MaterialPair& pp, const MaterialPair& pw, Vec3<double> lo, Vec3<double> hi) {
  RodSimulation<double, Model> s(2);
  s.table.set(0, 0, pp);
  s.table.set(0, 1, pw);
  s.table.set(1, 1, pw);
  s.set_domain(lo, hi);
  return s;
}

// A rod (r = 1 mm, a = 2 mm) lying on a plane with its axis along y,
// moving along x at v0 with spin omega_y about its axis (friction 0.5).
using Friction = RodSimulation<double, SpringDashpotFriction>;
Friction rod_on_a_plane(double v0, double omega_y) {
  const double r = 1e-3, a = 2e-3;
  Friction s =
      make_rods<SpringDashpotFriction>(pair_params(1e4, 0.3, 0.5), pair_params(1e4, 0.3, 0.5), {-0.01, -0.01, -0.002}, {0.03, 0.01, 0.01});
  s.add_wall("floor", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  const double weight = kG * capsule_inertia(kDensity, r, a).mass;
  s.add_rod({0, 0, r - weight / (2 * 1e4)}, {v0, 0, 0}, {0, omega_y, 0}, kAlongY, r, a, kDensity, 0);  // each end carries half
  s.prepare();
  return s;
}

// a. Rolling about its axis: the contact points lie at r_c = r - delta / 2
// from the axis (midway through the overlap delta = weight / (2 k_n) of
// each end, 1e-5 r; kernels/capsule_walls.hpp), so it rolls without
// slipping at v = omega r_c, started so. It rolls on at constant speed (no
// rolling resistance in the model): v - omega r_c and v - v0 stay below
// 1e-9 v0 and the axis horizontal to 1e-12 over 0.05 s (5 mm of travel);
// v and omega r differ by the overlap's 1e-5, no more.
TEST(RodMotion, RodRollingAboutItsAxisRollsOnWithoutSlipping) {
  omp_set_num_threads(1);
  const double r = 1e-3, v0 = 0.1;
  const double delta = kG * capsule_inertia(kDensity, r, 2e-3).mass / (2 * 1e4), r_c = r - delta / 2;
  Friction s = rod_on_a_plane(v0, v0 / r_c);
  double worst_slip = 0, worst_speed = 0, worst_tilt = 0, worst_vs_r = 0;
  while (s.time_s < 0.05) {
    s.step();
    const Vec3<double> v = s.particles.velocity[0], w = s.particles.angular_velocity[0];
    const double r_contact = r - (r - s.particles.position[0].z) / 2;
    worst_slip = std::max(worst_slip, std::abs(v.x - w.y * r_contact));
    worst_speed = std::max(worst_speed, std::abs(v.x - v0));
    worst_tilt = std::max(worst_tilt, std::abs(body_axis(s.particles.orientation[0]).z));
    worst_vs_r = std::max(worst_vs_r, std::abs(v.x - w.y * r));
  }
  std::printf(
      "rolling rod: %.4f m travelled; |v - omega r_c| <= %.3g, |v - v0| <= %.3g m/s, |v - omega r| <= %.3g m/s, axis tilt <= %.3g; %lld "
      "points\n",
      s.particles.position[0].x, worst_slip, worst_speed, worst_vs_r, worst_tilt, (long long)s.walls()[0].load.contacts);
  EXPECT_EQ(s.walls()[0].load.contacts, 2);
  EXPECT_GT(s.particles.position[0].x, 0.99 * v0 * s.time_s);
  EXPECT_LT(worst_slip, 1e-9 * v0);
  EXPECT_LT(worst_speed, 1e-9 * v0);
  EXPECT_LT(worst_vs_r, 1e-5 * v0);
  EXPECT_LT(worst_tilt, 1e-12);
}

// Sliding without spin: friction mu m g slows it (dv/dt = -mu g) and spins
// it up about its axis (the moment about the centre of the contact line's
// force is r mu m g, and the moment of inertia about the axis is I_axial:
// d omega / dt = r mu m g / I_axial). The slip v - omega r vanishes at
// t = v0 / (mu g (1 + m r^2 / I_axial)), where v = omega r =
// v0 / (1 + I_axial / (m r^2)): the sphere's 5/7 with I_axial = 2/5 m r^2;
// for this rod (cylinder 3/4 of the mass at m r^2 / 2, caps 1/4 at
// 2/5 m r^2) I_axial = 0.475 m r^2 and v = 0.678 v0. To 1 % in time and
// 0.2 % of v0 in speed, as the spheres' test.
TEST(RodMotion, SlidingRodReachesRollingAtTheAxialMomentsFraction) {
  omp_set_num_threads(1);
  const double r = 1e-3, v0 = 0.1, mu = 0.5;
  Friction s = rod_on_a_plane(v0, 0);
  const double ratio = 1 / (s.particles.inv_inertia_axial[0] * r * r / s.particles.inv_mass[0]);  // I_axial / (m r^2)
  const double v_roll = v0 / (1 + ratio), t_roll = v0 / (mu * kG * (1 + 1 / ratio));
  double t_found = -1, worst_tilt = 0;
  while (s.time_s < 2 * t_roll) {
    s.step();
    const double slip = s.particles.velocity[0].x - s.particles.angular_velocity[0].y * r;
    if (t_found < 0 && slip < 1e-3 * v0) t_found = s.time_s;
    worst_tilt = std::max(worst_tilt, std::abs(body_axis(s.particles.orientation[0]).z));
  }
  std::printf("sliding rod: I_axial = %.6f m r^2; rolling from t = %.5f s (closed form %.5f s) at v = %.6f, omega r = %.6f m/s (%.6f)\n",
              ratio, t_found, t_roll, s.particles.velocity[0].x, s.particles.angular_velocity[0].y * r, v_roll);
  EXPECT_NEAR(ratio, 0.475, 1e-12);
  EXPECT_NEAR(t_found, t_roll, 0.01 * t_roll);
  EXPECT_NEAR(s.particles.velocity[0].x, v_roll, 0.002 * v0);
  EXPECT_NEAR(s.particles.angular_velocity[0].y * r, v_roll, 0.002 * v0);
  EXPECT_LT(worst_tilt, 1e-12);
}

// b. An elastic gas (ElasticSpring: no damping, no friction) of 64 rods of
// aspect ratio 3 (a = 2 r), no gravity, stepped at t_c / 50.
using Elastic = RodSimulation<double, ElasticSpring>;
// In a box of elastic plane walls: lattice start, random velocities and spins.
// Without walls: the domain reaches far enough for the cloud to fly apart.
Elastic elastic_gas(bool walls) {
  const double box = 0.0125, r = 0.5e-3, spacing = box / 4, margin = walls ? 0.001 : 0.03;
  Elastic s = make_rods<ElasticSpring>(pair_params(1e4, 1), pair_params(1e4, 1), {-margin, -margin, -margin},
                                       {box + margin, box + margin, box + margin});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = 0.02;
  if (walls) add_box_walls(s, box);
  SplitMix64 rng(3);
  const Vec3<double> centre{box / 2, box / 2, box / 2};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) {
        const Vec3<double> x{(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing};
        const Quat<double> q = normalized(Quat<double>{rng.normal(), rng.normal(), rng.normal(), rng.normal()});
        Vec3<double> v{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        if (!walls) v = v + (-300.0) * (x - centre);  // in free space: converging, so that they collide before they fly apart
        s.add_rod(x, v, {rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(-300, 300)}, q, r, 2 * r, kDensity, 0);
      }
  return s;
}

std::int64_t touching_points(const Elastic& s) {
  std::int64_t n = s.pair_contacts;
  for (const auto& w : s.walls()) n += w.load.contacts;
  return n;
}

// In the box: the kinetic energy (translational + rotational) at every
// step with no contact (the springs' energy then 0) stays within 1e-4 of
// its initial value over 1e5 steps (measured: 3.5e-5 over ~3e4 such
// steps). Velocity Verlet does not keep a contact's energy exactly (the
// onset and end of a contact fall between steps), so the bound is on a
// drift, not zero.
TEST(RodMotion, ElasticRodGasKeepsItsEnergy) {
  omp_set_num_threads(2);
  Elastic s = elastic_gas(true);
  s.prepare();
  const double e0 = s.kinetic_energy();
  double worst = 0;
  std::int64_t free_steps = 0, points = 0;
  for (int k = 0; k < 100000; ++k) {
    s.step();
    const std::int64_t touching = touching_points(s);
    points += touching;
    if (touching > 0) continue;
    ++free_steps;
    worst = std::max(worst, std::abs(s.kinetic_energy() - e0) / e0);
  }
  std::printf("elastic rod gas: dt %.3g s, %lld point-steps in contact, %lld steps without; there |E - E0| / E0 <= %.3g\n", s.dt(),
              (long long)points, (long long)free_steps, worst);
  EXPECT_GT(points, 10000);
  EXPECT_GT(free_steps, 1000);
  EXPECT_LT(worst, 1e-4);
  omp_set_num_threads(1);
}

// In free space (no walls): the total linear momentum sum m v and angular
// momentum sum (L_i + m x_i x v_i) about the origin are those of the start
// to rounding (the pair forces are opposite, their torques balance the
// orbital change, the free-rotor drift keeps each L_i), through the
// collisions of a converging cloud: P to 1e-13 of sum m |v| (measured
// 3e-16), L to 1e-12 of sum |L_i| + m |x_i| |v_i| (measured 4e-14).
TEST(RodMotion, ElasticRodGasInFreeSpaceKeepsItsMomenta) {
  omp_set_num_threads(2);
  Elastic s = elastic_gas(false);
  s.prepare();
  auto momenta = [&](double& p_scale, double& l_scale, Vec3<double>& p, Vec3<double>& l) {
    p = {0, 0, 0};
    l = {0, 0, 0};
    p_scale = l_scale = 0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const double m = 1 / s.particles.inv_mass[i];
      const Vec3<double> x = s.particles.position[i], v = s.particles.velocity[i], li = s.particles.angular_momentum[i];
      p = p + m * v;
      l = l + li + m * cross(x, v);
      p_scale += m * norm(v);
      l_scale += norm(li) + m * norm(x) * norm(v);
    }
  };
  double p_scale, l_scale;
  Vec3<double> p0, l0, p, l;
  momenta(p_scale, l_scale, p0, l0);
  std::int64_t points = 0;
  for (int k = 0; k < 20000; ++k) {
    s.step();
    points += s.pair_contacts;
  }
  double p_scale1, l_scale1;
  momenta(p_scale1, l_scale1, p, l);
  std::printf("rod gas in free space: %lld point-steps in contact; |P - P0| = %.3g of sum m|v|, |L - L0| = %.3g of its scale\n",
              (long long)points, norm(p - p0) / p_scale, norm(l - l0) / l_scale);
  EXPECT_GT(points, 1000);
  EXPECT_LT(norm(p - p0), 1e-13 * p_scale);
  EXPECT_LT(norm(l - l0), 1e-12 * l_scale);
  omp_set_num_threads(1);
}

}  // namespace
}  // namespace mixstress::testing
