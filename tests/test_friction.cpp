// Tangential and rolling friction against rigid-body mechanics of a solid
// sphere on a plane (I = 2/5 m r^2).
#include <gtest/gtest.h>

#include "host/random.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

constexpr double kG = 9.81, kR = 1.5e-3, kKn = 4.5e5;

// A sphere resting on the plane z = 0 at its static overlap.
template <class Model>
Simulation<double, Model> sphere_on_plane(double mu, double mu_r, Vec3<double> v, Vec3<double> w, double dt_fraction = 0.02) {
  auto s =
      make_sim<double, Model>(pair_params(1.2e5, 0.42, mu, mu_r), pair_params(kKn, 0.42, mu, mu_r), {-1, -0.01, -0.001}, {1, 0.01, 0.01});
  s.edit_settings().dt_fraction_of_contact_time = dt_fraction;
  s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  const double m = sphere_mass(kR);
  s.add_sphere({0, 0, kR - m * kG / kKn}, v, w, kR, kDensity, 0);
  s.prepare();
  return s;
}

TEST(Friction, SlidingSphereReachesRollingAtFiveSevenths) {
  omp_set_num_threads(1);
  const double v0 = 1.0, mu = 0.5;
  auto s = sphere_on_plane<SpringDashpotFriction>(mu, 0, {v0, 0, 0}, {0, 0, 0});
  expect_rolling_at_five_sevenths(s, v0, mu, kR, kG, "linear");
}

TEST(Friction, RollingResistanceDeceleratesAtFiveSeventhsMuRGAndStops) {
  omp_set_num_threads(1);
  const double v0 = 0.05, mu_r = 0.1;
  auto s = sphere_on_plane<SpringDashpotFrictionRolling>(0.5, mu_r, {v0, 0, 0}, {0, v0 / kR, 0});
  const double a = 5.0 / 7 * mu_r * kG, t_stop = v0 / a;
  // Deceleration from a fit of v(t) over the middle of the roll.
  double st = 0, sv = 0, stt = 0, stv = 0;
  int k = 0;
  double v_min = 1, w_min = 1, w_late = 0;
  while (s.time_s < 1.5 * t_stop) {
    s.step();
    const double t = s.time_s, v = s.particles.velocity[0].x;
    if (t > 0.1 * t_stop && t < 0.8 * t_stop) {
      st += t;
      sv += v;
      stt += t * t;
      stv += t * v;
      ++k;
    }
    if (t > t_stop) {
      v_min = std::min(v_min, v);
      w_min = std::min(w_min, s.particles.angular_velocity[0].y);
    }
    if (t > 1.2 * t_stop) w_late = std::max(w_late, std::abs(s.particles.angular_velocity[0].y));
  }
  const double slope = (k * stv - st * sv) / (k * stt - st * st);
  // Without the limit the torque would flip the spin by mu_r m g r dt / I per step.
  const double chatter = mu_r * kG * s.dt() / (0.4 * kR);
  std::printf(
      "deceleration %.5f m/s^2 (analytic %.5f); after the stop: min v = %.3g m/s, min w = %.3g rad/s, late max |w| = "
      "%.3g rad/s (one-step reversal %.3g rad/s)\n",
      -slope, a, v_min, w_min, w_late, chatter);
  EXPECT_NEAR(-slope, a, 0.01 * a);
  // Stopped and not rolling back: velocities stay at zero to within a tiny
  // elastic jitter of the tangential spring.
  EXPECT_GT(v_min, -1e-4 * v0);
  EXPECT_GT(w_min * kR, -1e-4 * v0);
  EXPECT_LT(std::abs(s.particles.velocity[0].x), 1e-4 * v0);
  EXPECT_LT(w_late, 0.1 * chatter);
  EXPECT_LT(std::abs(s.particles.angular_velocity[0].y) * kR, 1e-4 * v0);
}

// The forces before the first step: the rolling torque is limited by the
// step it will act over (it may stop the spin within that step, not
// reverse it), as at every later step; the evaluation follows no step, so
// no tangential spring grows.
TEST(Friction, FirstEvaluationLimitsTheRollingTorqueByTheComingStep) {
  omp_set_num_threads(1);
  const double mu_r = 0.1, m = sphere_mass(kR), inertia = 0.4 * m * kR * kR;
  // A spin that one step's full rolling torque mu_r m g R would reverse
  // twice over: the limit is half the full torque. (The step is the scene's
  // own; a probe scene gives it before the spin is chosen.)
  const double dt = sphere_on_plane<SpringDashpotFrictionRolling>(0, mu_r, {0, 0, 0}, {0, 0, 0}).dt();
  const double full = mu_r * m * kG * kR, w0 = 0.5 * full * dt / inertia;
  auto s = sphere_on_plane<SpringDashpotFrictionRolling>(0, mu_r, {0, 0, 0}, {0, w0, 0});
  ASSERT_EQ(s.dt(), dt);
  const double inv_i = double(s.particles.inv_inertia[0]);
  const double torque_y = s.particles.torque[0].y;
  std::printf("first evaluation: rolling torque %.6g N m (limit %.6g, full %.6g)\n", torque_y, -w0 / (dt * inv_i), -full);
  EXPECT_NEAR(torque_y, -w0 / (dt * inv_i), 1e-9 * full);
  EXPECT_EQ(s.particles.torque[0].x, 0.0);
  // Kicked by half a step of it, the spin is half gone, never reversed.
  s.step();
  EXPECT_GT(s.particles.angular_velocity[0].y, 0.0);
}

// ---- high friction (issue 21) ------------------------------------------
// The bed's time step is ~0.05 of the shortest contact time; the tests below
// run at that fraction, with mu_s up to the input range's top.

// The tangential spring is stable at high mu_s at the bed's time step: the
// slip-to-roll transition is that of rigid-body mechanics at any mu_s.
TEST(HighFriction, SlidingSphereReachesFiveSeventhsAtAnyMu) {
  omp_set_num_threads(1);
  for (double mu : {1.0, 2.0, 10.0}) {
    const double v0 = 1.0;
    auto s = sphere_on_plane<SpringDashpotFriction>(mu, 0, {v0, 0, 0}, {0, 0, 0}, 0.05);
    const double t_roll = 2 * v0 / (7 * mu * kG);
    double v_max = 0, w_max = 0;
    while (s.time_s < t_roll + 0.01) {
      s.step();
      v_max = std::max(v_max, std::sqrt(norm2(s.particles.velocity[0])));
      w_max = std::max(w_max, std::sqrt(norm2(s.particles.angular_velocity[0])) * kR);
    }
    std::printf("mu_s %4.1f: v = %.6f m/s, w r = %.6f m/s (5/7 v0 = %.6f), largest |v| %.6f, |w| r %.6f m/s\n", mu,
                s.particles.velocity[0].x, s.particles.angular_velocity[0].y * kR, 5.0 / 7 * v0, v_max, w_max);
    EXPECT_NEAR(s.particles.velocity[0].x, 5.0 / 7 * v0, 0.002 * v0) << "mu_s " << mu;
    EXPECT_NEAR(s.particles.angular_velocity[0].y * kR, 5.0 / 7 * v0, 0.002 * v0) << "mu_s " << mu;
    EXPECT_LE(v_max, v0 * (1 + 1e-6)) << "mu_s " << mu;
    EXPECT_LE(w_max, 5.0 / 7 * v0 * (1 + 1e-3)) << "mu_s " << mu;
  }
}

// Spheres dropped into a closed box of fixed walls: nothing does work on
// them but gravity, so kinetic plus potential energy never exceeds its
// start, and the pile comes to rest.
TEST(HighFriction, PileInABoxNeverGainsEnergyAndComesToRest) {
  omp_set_num_threads(1);
  for (double mu : {1.0, 2.0, 10.0}) {
    const double box = 0.012;
    auto s = make_sim<double, SpringDashpotFrictionRolling>(pair_params(1.2e5, 0.42, mu, 0.1), pair_params(4.5e5, 0.42, mu, 0.1),
                                                            {-0.001, -0.001, -0.001}, {box + 0.001, box + 0.001, 0.03});
    s.edit_settings().dt_fraction_of_contact_time = 0.05;
    add_box_walls(s, box);
    SplitMix64 rng(7);
    const double spacing = 3.4e-3;           // clear of each other and the walls
    for (int layer = 0; layer < 3; ++layer)  // the lid (z+) at `box` is clear of the top layer
      for (double x = spacing / 2; x < box - 1e-3; x += spacing)
        for (double y = spacing / 2; y < box - 1e-3; y += spacing) {
          // Drawn in this order on every compiler (an argument list's order
          // of evaluation is the compiler's: GCC's gave another pile).
          const double jx = rng.uniform(-1e-4, 1e-4), jy = rng.uniform(-1e-4, 1e-4);
          const double vx = rng.uniform(-0.05, 0.05), vy = rng.uniform(-0.05, 0.05), r = rng.uniform(1.2e-3, 1.5e-3);
          s.add_sphere({x + jx, y + jy, spacing * (layer + 0.5)}, {vx, vy, 0}, {0, 0, 0}, r, kDensity, 0);
        }
    s.prepare();
    auto energy = [&] {
      double pe = 0;
      for (std::size_t i = 0; i < s.particles.size(); ++i) pe += kG / s.particles.inv_mass[i] * s.particles.position[i].z;
      return s.kinetic_energy() + pe;
    };
    const double e0 = energy();
    double e_max = e0, v_max = 0, weight_scale = 0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) weight_scale += kG / s.particles.inv_mass[i] * kR;
    const auto steps = static_cast<std::int64_t>(0.25 / s.dt());
    for (std::int64_t k = 0; k < steps; ++k) {
      s.step();
      if (k % 20 == 0) {
        e_max = std::max(e_max, energy());
        for (const auto& v : s.particles.velocity) v_max = std::max(v_max, std::sqrt(norm2(v)));
      }
    }
    const double ke = s.kinetic_energy() / double(s.particles.size());
    std::printf("mu_s %4.1f: %zu spheres, energy gain %.3g J (scale m g r %.3g J), largest speed %.3g m/s, final KE %.3g J per sphere\n",
                mu, s.particles.size(), e_max - e0, weight_scale, v_max, ke);
    EXPECT_LE(e_max - e0, 1e-3 * weight_scale) << "mu_s " << mu;
    // Free fall from the top of the lattice: sqrt(2 g h) ~ 0.4 m/s.
    EXPECT_LT(v_max, 0.5) << "mu_s " << mu;
    EXPECT_LT(ke, 1e-9) << "mu_s " << mu;
  }
}

// The mechanism of issue 21 in one sphere: a blade of the impeller (78 rpm,
// 0.5 mm above the base, prescribed rotation) drags a sphere over the base.
// The blade pushes at the equator, the base's friction rolls the sphere
// forward and the blade's friction resists that roll by pressing the sphere
// down; for a sphere that sticks to the blade and slides on the base, torque
// and force balance give a push F = mu_s m g / (1 - mu_s): finite below
// mu_s = 1, none above. Coulomb friction self-locks the sphere between blade
// and base, and a rigid blade with a prescribed speed then presses it
// harder with every step it advances.
TEST(HighFriction, BladeDragsSphereOverBaseBelowMuOneAndWedgesItAbove) {
  omp_set_num_threads(1);
  for (double mu : {0.5, 2.0}) {
    auto s = make_sim<double, SpringDashpotFrictionRolling>(pair_params(1.2e5, 0.42, mu, 0.1), pair_params(4.5e5, 0.42, mu, 0.1),
                                                            {-0.05, -0.05, -0.001}, {0.05, 0.05, 0.02});
    s.edit_settings().dt_s = 7.5e-7;
    s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
    const int body = s.add_body("impeller", 78 * 2 * M_PI / 60);
    const double h = 1.5e-3;
    s.add_wall("blade", RectanglePrism<double>::make(RectangleShape<double>::make(0, 0.005, 0.042, h), 0.0005, 0.0165), 1, body);
    const double m = sphere_mass(kR);
    s.add_sphere({0.03, h + kR + 1e-5, kR - m * kG / kKn}, {0, 0, 0}, {0, 0, 0}, kR, kDensity, 0);
    s.prepare();
    double f_max = 0, f_sum = 0;
    int n = 0;
    while (s.time_s < 0.05) {
      s.step();
      // After the blade's impact on the sphere (~1 N for a few steps).
      if (s.time_s > 0.01) {
        const double f = std::sqrt(norm2(s.walls()[1].load.force));
        f_max = std::max(f_max, f);
        f_sum += f;
        ++n;
      }
    }
    const double weight = m * kG;
    std::printf("mu_s %.1f: mean blade force %.3g m g, largest %.3g N = %.3g m g, sphere at (%.4f %.4f %.4f) m\n", mu, f_sum / n / weight,
                f_max, f_max / weight, s.particles.position[0].x, s.particles.position[0].y, s.particles.position[0].z);
    // Below mu_s = 1 the sphere runs ahead and bounces back (restitution
    // 0.42): a mean push of the order of the friction on the base. Above,
    // the push reaches ~10^6 m g and drives the sphere into the base.
    if (mu < 1) {
      EXPECT_LT(f_sum / n, 2 * weight);
      EXPECT_GT(s.particles.position[0].z, 0.99 * kR);
    } else {
      EXPECT_GT(f_sum / n, 1e3 * weight);
      EXPECT_LT(s.particles.position[0].z, 0.9 * kR);
    }
  }
}

}  // namespace
}  // namespace mixstress::testing
