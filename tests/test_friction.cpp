// Tangential and rolling friction against rigid-body mechanics of a solid
// sphere on a plane (I = 2/5 m r^2).
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace mixstress::testing {
namespace {

constexpr double kG = 9.81, kR = 1.5e-3, kKn = 4.5e5;

// A sphere resting on the plane z = 0 at its static overlap.
template <class Model>
Simulation<double, Model> sphere_on_plane(double mu, double mu_r, Vec3<double> v, Vec3<double> w) {
  auto s = make_sim<double, Model>(pair_params(1.2e5, 0.42, mu, mu_r), pair_params(kKn, 0.42, mu, mu_r), {-1, -0.01, -0.001},
                                   {1, 0.01, 0.01});
  s.settings.dt_fraction_of_contact_time = 0.02;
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
  const double t_roll = 2 * v0 / (7 * mu * kG);
  double t_found = -1;
  while (s.time_s < 2 * t_roll) {
    s.step();
    const double slip = s.particles.velocity[0].x - s.particles.angular_velocity[0].y * kR;
    if (t_found < 0 && slip < 1e-3 * v0) t_found = s.time_s;
  }
  std::printf("rolling from t = %.5f s (analytic %.5f s) at v = %.6f m/s (5/7 v0 = %.6f m/s)\n", t_found, t_roll,
              s.particles.velocity[0].x, 5.0 / 7 * v0);
  EXPECT_NEAR(t_found, t_roll, 0.01 * t_roll);
  EXPECT_NEAR(s.particles.velocity[0].x, 5.0 / 7 * v0, 0.002 * v0);
  EXPECT_NEAR(s.particles.angular_velocity[0].y * kR, 5.0 / 7 * v0, 0.002 * v0);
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
    if (t > 0.1 * t_stop && t < 0.8 * t_stop) { st += t; sv += v; stt += t * t; stv += t * v; ++k; }
    if (t > t_stop) { v_min = std::min(v_min, v); w_min = std::min(w_min, s.particles.angular_velocity[0].y); }
    if (t > 1.2 * t_stop) w_late = std::max(w_late, std::abs(s.particles.angular_velocity[0].y));
  }
  const double slope = (k * stv - st * sv) / (k * stt - st * st);
  // Without the limit the torque would flip the spin by mu_r m g r dt / I per step.
  const double chatter = mu_r * kG * s.dt() / (0.4 * kR);
  std::printf("deceleration %.5f m/s^2 (analytic %.5f); after the stop: min v = %.3g m/s, min w = %.3g rad/s, late max |w| = "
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

}  // namespace
}  // namespace mixstress::testing
