// Rods (sphero-cylinders) as particles of the engine (host/rod_simulation.hpp),
// each against an exact or analytic result: a rod lying on a plane on two
// points (no rocking, its weight on the plane), a rod of half length 0
// against the sphere engine, the restitution of a rod dropped flat, a rod
// across two rods (half its weight on each), a rod dragged round by a
// turning wall, torque-free precession, the same bits on 1, 2 and 4
// threads, and bad input refused by name.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "host/rod_simulation.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

using Model = SpringDashpotFriction;
using Rods = RodSimulation<double, Model>;

// Material 0 the particles, 1 the walls.
Rods make_rods(const MaterialPair& pp, const MaterialPair& pw, Vec3<double> lo, Vec3<double> hi) {
  Rods s(2);
  s.table.set(0, 0, pp);
  s.table.set(0, 1, pw);
  s.table.set(1, 1, pw);
  s.set_domain(lo, hi);
  return s;
}

// Body z (the axis) along lab x, along lab y.
const Quat<double> kAlongX{std::sqrt(0.5), 0, std::sqrt(0.5), 0};
const Quat<double> kAlongY{std::sqrt(0.5), -std::sqrt(0.5), 0, 0};
const double kG = 9.81;

double mass_of(const Rods& s, std::int32_t id) { return 1 / s.particles.inv_mass[s.slot_of(id)]; }

// a. A rod lying on a plane rests on its two ends: it does not rock (its
// angular velocity stays at rounding level; on one point it would tip and
// rock at ~ sqrt(g / a)), and once the damping has settled it the plane
// carries its weight to 1e-6.
TEST(Rods, RodOnAPlaneRestsOnTwoPointsWithoutRocking) {
  omp_set_num_threads(1);
  const double r = 1e-3, a = 2e-3;
  Rods s = make_rods(pair_params(1e4, 0.3, 0.5), pair_params(1e4, 0.3, 0.5), {-0.01, -0.01, -0.002}, {0.01, 0.01, 0.01});
  s.add_wall("floor", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_rod({0, 0, r - 1e-7}, {0, 0, 0}, {0, 0, 0}, kAlongX, r, a, kDensity, 0);
  s.prepare();
  double largest_spin = 0;
  while (s.time_s < 0.02) {
    s.step();
    largest_spin = std::max(largest_spin, norm(s.particles.angular_velocity[0]));
  }
  const WallLoad<double> load = s.walls()[0].load;
  const double weight = mass_of(s, 0) * kG;
  std::printf("rod on a plane: %lld points, load %.12g N (weight %.12g N), largest |omega| %.3g rad/s\n", (long long)load.contacts,
              -load.force.z, weight, largest_spin);
  EXPECT_EQ(load.contacts, 2);
  EXPECT_NEAR(-load.force.z, weight, 1e-6 * weight);
  EXPECT_LT(largest_spin, 1e-6);
  EXPECT_NEAR(s.particles.position[0].z, r - weight / (2 * 1e4), 1e-3 * weight / 1e4);  // each end carries half
}

// The same in single precision (the GPU's type): the weight on the plane
// to float's precision; |omega| stays at the noise of float positions
// (5e-3 rad/s: 6e-11 m of rounding on overlaps of 1e-8 m), where a rod on
// one point rocks at ~60 rad/s.
TEST(Rods, RodOnAPlaneInFloat) {
  omp_set_num_threads(1);
  const double r = 1e-3, a = 2e-3;
  RodSimulation<float, Model> s(2);
  s.table.set(0, 0, pair_params(1e4, 0.3, 0.5));
  s.table.set(0, 1, pair_params(1e4, 0.3, 0.5));
  s.table.set(1, 1, pair_params(1e4, 0.3, 0.5));
  s.set_domain({-0.01, -0.01, -0.002}, {0.01, 0.01, 0.01});
  s.add_wall("floor", PlaneWall<float>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_rod({0, 0, r - 1e-7}, {0, 0, 0}, {0, 0, 0}, kAlongX, r, a, kDensity, 0);
  s.prepare();
  while (s.time_s < 0.02) s.step();
  const double weight = kG / s.particles.inv_mass[0];
  std::printf("float: load %.7g N (weight %.7g N), |omega| %.3g rad/s\n", -s.walls()[0].load.force.z, weight,
              norm(s.particles.angular_velocity[0]));
  EXPECT_EQ(s.walls()[0].load.contacts, 2);
  EXPECT_NEAR(-s.walls()[0].load.force.z, weight, 1e-5 * weight);
  EXPECT_LT(norm(s.particles.angular_velocity[0]), 1e-2f);
}

// b. Half length 0 is a sphere: the sphere engine's trajectory to 1e-12
// (positions of the radius, velocities of the impact speed, spins of
// speed / radius), for a sphere dropped obliquely with spin on a plane and
// an oblique pair collision with friction.
void expect_same_as_spheres(bool plane, const std::function<void(std::function<void(Vec3<double>, Vec3<double>, Vec3<double>)>)>& add,
                            double r, double v_scale, int steps) {
  const MaterialPair pp = pair_params(1e4, 0.5, 0.4), pw = pair_params(2e4, 0.6, 0.3);
  auto spheres = make_sim<double, Model>(pp, pw, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  Rods rods = make_rods(pp, pw, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  for (auto* settings : {&spheres.edit_settings(), &rods.edit_settings()}) {
    settings->dt_s = 2e-7;
    if (!plane) settings->gravity_m_s2 = {0, 0, 0};
  }
  if (plane) {
    spheres.add_wall("floor", PlaneWall<double>{{0, 0, -0.002}, {0, 0, 1}}, 1);
    rods.add_wall("floor", PlaneWall<double>{{0, 0, -0.002}, {0, 0, 1}}, 1);
  }
  add([&](Vec3<double> x, Vec3<double> v, Vec3<double> w) {
    spheres.add_sphere(x, v, w, r, kDensity, 0);
    rods.add_sphere(x, v, w, r, kDensity, 0);
  });
  spheres.prepare();
  rods.prepare();
  double worst_x = 0, worst_v = 0, worst_w = 0;
  std::int64_t contact_steps = 0;
  for (int k = 0; k < steps; ++k) {
    spheres.step();
    rods.step();
    contact_steps += rods.pair_contacts + (plane ? rods.walls()[0].load.contacts : 0) > 0;
    for (std::size_t i = 0; i < spheres.particles.size(); ++i) {
      const std::int64_t j = rods.slot_of(spheres.particles.id[i]);
      worst_x = std::max(worst_x, norm(spheres.particles.position[i] - rods.particles.position[j]) / r);
      worst_v = std::max(worst_v, norm(spheres.particles.velocity[i] - rods.particles.velocity[j]) / v_scale);
      worst_w = std::max(worst_w, norm(spheres.particles.angular_velocity[i] - rods.particles.angular_velocity[j]) * r / v_scale);
    }
  }
  std::printf("%s: %lld steps in contact; largest relative differences x %.3g, v %.3g, omega %.3g\n", plane ? "sphere on a plane" : "pair",
              (long long)contact_steps, worst_x, worst_v, worst_w);
  EXPECT_GT(contact_steps, 50);
  EXPECT_LT(worst_x, 1e-12);
  EXPECT_LT(worst_v, 1e-12);
  EXPECT_LT(worst_w, 1e-12);
}

TEST(Rods, HalfLengthZeroIsTheSphereOnAPlane) {
  omp_set_num_threads(1);
  const double r = 1e-3;
  expect_same_as_spheres(
      true,
      [&](auto add) {
        add({0, 0, -0.002 + r + 2e-5}, {0.2, -0.1, -0.5}, {30, 80, 10});
      },
      r, 0.5, 2000);
}

TEST(Rods, HalfLengthZeroIsTheSphereInAnObliquePairCollision) {
  omp_set_num_threads(1);
  const double r = 1e-3;
  expect_same_as_spheres(
      false,
      [&](auto add) {
        add({-r - 2e-5, 0, 0}, {0.5, 0.1, 0}, {0, 0, 40});
        add({r + 2e-5, 0.4 * r, 0.1 * r}, {-0.5, 0, 0.05}, {20, 0, 0});
      },
      r, 0.5, 2000);
}

// c. A rod dropped flat (no gravity, no friction) rebounds with the model's
// restitution: its two points of weight 1 share its mass, so together they
// are one contact of twice the stiffness (to 1 %, as the spheres' impact
// test; the step is 1/100 of the contact time). On a plane, and on a
// parallel rod (the pair's two-point regime). Dropped end-first (axis
// vertical) it strikes on one point on its axis: the lever arm is zero, so
// the contact's mass is the rod's (on a plane) or half of it (end to end
// on another vertical rod), and it rebounds as a sphere does. Neither
// turns.
double drop_restitution(bool on_rod, bool end_first, double e, double& largest_spin) {
  const double r = 1e-3, a = 3e-3, v = 0.5;
  const double extent = end_first ? a + r : r;  // below the centre
  const Quat<double> q = end_first ? identity_quat<double>() : kAlongX;
  Rods s = make_rods(pair_params(1e4, e), pair_params(1e4, e), {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.02});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = 0.01;
  if (on_rod) {
    s.add_rod({0, 0, 0}, {0, 0, v}, {0, 0, 0}, q, r, a, kDensity, 0);
    s.add_rod({0, 0, 2 * extent + 1e-5}, {0, 0, -v}, {0, 0, 0}, q, r, a, kDensity, 0);
  } else {
    s.add_wall("floor", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
    s.add_rod({0, 0, extent + 1e-5}, {0, 0, -v}, {0, 0, 0}, q, r, a, kDensity, 0);
  }
  s.prepare();
  const double v_in = on_rod ? 2 * v : v;
  bool touched = false;
  largest_spin = 0;
  for (int k = 0; k < 200000; ++k) {
    s.step();
    const std::int64_t points = on_rod ? s.pair_contacts : s.walls()[0].load.contacts;
    if (points > 0) {
      EXPECT_EQ(points, end_first ? 1 : 2) << "step " << k;
      touched = true;
    }
    for (std::size_t i = 0; i < s.particles.size(); ++i) largest_spin = std::max(largest_spin, norm(s.particles.angular_velocity[i]));
    if (touched && points == 0) break;
  }
  EXPECT_TRUE(touched);
  const std::int64_t top = s.slot_of(on_rod ? 1 : 0);
  const double v_out = on_rod ? s.particles.velocity[top].z - s.particles.velocity[1 - top].z : s.particles.velocity[top].z;
  return v_out / v_in;
}

TEST(Rods, RodDroppedFlatOrEndFirstReboundsWithTheModelsRestitution) {
  omp_set_num_threads(1);
  for (bool end_first : {false, true})
    for (bool on_rod : {false, true})
      for (double e : {0.3, 0.8}) {
        double spin = 0;
        const double got = drop_restitution(on_rod, end_first, e, spin);
        std::printf("rod dropped %s on a %s: e = %.5f (model %.2f), largest |omega| %.3g rad/s\n", end_first ? "end-first" : "flat",
                    on_rod ? "rod" : "plane", got, e, spin);
        EXPECT_NEAR(got, e, 0.01 * e) << (end_first ? "end-first " : "flat ") << (on_rod ? "on a rod" : "on a plane");
        EXPECT_LT(spin, 1e-6);
      }
}

// d. A rod lying across two parallel rods that lie on two slabs (rectangle
// prisms, one under each): each slab carries its rod and half the top
// rod's weight, to 1e-6 of that weight, once settled.
TEST(Rods, RodAcrossTwoRodsPutsHalfItsWeightOnEach) {
  omp_set_num_threads(1);
  const double r = 1e-3, a = 3e-3, d = 2.5e-3;
  Rods s = make_rods(pair_params(1e4, 0.3, 0.5), pair_params(1e4, 0.3, 0.5), {-0.01, -0.01, -0.004}, {0.01, 0.01, 0.01});
  s.add_wall("slab+", RectanglePrism<double>::make(RectangleShape<double>::make(M_PI / 2, d - 1.5e-3, d + 1.5e-3, 6e-3), -2e-3, 0), 1);
  s.add_wall("slab-", RectanglePrism<double>::make(RectangleShape<double>::make(-M_PI / 2, d - 1.5e-3, d + 1.5e-3, 6e-3), -2e-3, 0), 1);
  s.add_rod({0, d, r - 1e-7}, {0, 0, 0}, {0, 0, 0}, kAlongX, r, a, kDensity, 0);
  s.add_rod({0, -d, r - 1e-7}, {0, 0, 0}, {0, 0, 0}, kAlongX, r, a, kDensity, 0);
  s.add_rod({0, 0, 3 * r - 3e-7}, {0, 0, 0}, {0, 0, 0}, kAlongY, r, a, kDensity, 0);
  s.prepare();
  while (s.time_s < 0.03) s.step();
  const double w_bottom = mass_of(s, 0) * kG, w_top = mass_of(s, 2) * kG;
  for (int k = 0; k < 2; ++k) {
    const WallLoad<double> load = s.walls()[k].load;
    std::printf("%s: %lld points, load %.12g N (its rod + half the top rod: %.12g N)\n", s.walls()[k].name.c_str(),
                (long long)load.contacts, -load.force.z, w_bottom + w_top / 2);
    EXPECT_EQ(load.contacts, 2);
    EXPECT_NEAR(-load.force.z, w_bottom + w_top / 2, 1e-6 * w_top);
  }
  EXPECT_EQ(s.pair_contacts, 2);
}

// A rod lying centred on a turntable (a plane of a body turning at Omega
// about z): the surface velocity Omega e_z x point drags it by friction
// until it turns with the table, omega_z = Omega, and the table's load
// then has no torque about z (the rod needs none). To 1e-8: the rod lags
// by a steady 3.4e-10 Omega (the same at 0.05, 0.1 and 0.2 s), where the
// tangential springs, kept in the lab frame while the contact points turn,
// hold a radial stretch.
TEST(Rods, RodOnATurntableTurnsWithIt) {
  omp_set_num_threads(1);
  const double r = 1e-3, a = 2e-3, table_rate = 10;
  Rods s = make_rods(pair_params(1e4, 0.3, 0.5), pair_params(1e4, 0.3, 0.5), {-0.01, -0.01, -0.002}, {0.01, 0.01, 0.01});
  const int body = s.add_body("table", table_rate);
  s.add_wall("table", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1, body);
  s.add_rod({0, 0, r - 1e-7}, {0, 0, 0}, {0, 0, 0}, kAlongX, r, a, kDensity, 0);
  s.prepare();
  while (s.time_s < 0.05) s.step();
  const WallLoad<double> load = s.body_load(body);
  const double torque_scale = 0.5 * mass_of(s, 0) * kG * a;  // the friction's at the start
  std::printf("turntable: rod omega_z %.12g rad/s (table %.1f), table torque %.3g N m (sliding: ~%.3g)\n",
              s.particles.angular_velocity[0].z, table_rate, load.torque.z, torque_scale);
  EXPECT_NEAR(s.particles.angular_velocity[0].z, table_rate, 1e-8 * table_rate);
  EXPECT_LT(std::abs(load.torque.z), 1e-6 * torque_scale);
  EXPECT_LT(norm(s.particles.position[0] - Vec3<double>{0, 0, s.particles.position[0].z}), 1e-12);
}

// e. Torque-free precession in the engine: the axis turns about the fixed
// L at |L| / I_perp (the body's spin about its axis does not move it), to
// rounding after 20000 steps; L is unchanged to the bit.
TEST(Rods, TorqueFreeRodPrecessesAtTheAnalyticRate) {
  omp_set_num_threads(1);
  const double r = 1e-3, a = 4e-3;
  Rods s = make_rods(pair_params(1e4, 0.5), pair_params(1e4, 0.5), {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  const Quat<double> q0 = normalized(Quat<double>{0.9, 0.2, -0.3, 0.1});
  s.add_rod({0, 0, 0}, {0, 0, 0}, {40, -25, 70}, q0, r, a, kDensity, 0);
  s.prepare();
  const Vec3<double> L = s.particles.angular_momentum[0], n0 = body_axis(q0);
  const double rate = norm(L) * s.particles.inv_inertia[0];
  s.run(20000);
  const double angle = rate * s.time_s;
  const Vec3<double> u = (1 / norm(L)) * L;
  const Vec3<double> expected = std::cos(angle) * n0 + std::sin(angle) * cross(u, n0) + ((1 - std::cos(angle)) * dot(u, n0)) * u;
  const Vec3<double> axis = body_axis(s.particles.orientation[0]);
  std::printf("precession: %.3f rad at %.6g rad/s, axis off by %.3g\n", angle, rate, norm(axis - expected));
  EXPECT_GT(angle, 1.0);
  EXPECT_LT(norm(axis - expected), 1e-10);
  EXPECT_TRUE(s.particles.angular_momentum[0] == L);
}

// f. A pile of rods and spheres falling in a box, stepped on 1, 2 and 4
// threads (blocks of 64 particles: every thread has some): the same bits.
Rods rod_pile() {
  const double box = 0.02;
  Rods s =
      make_rods(pair_params(1e4, 0.5, 0.4), pair_params(1e4, 0.5, 0.4), {-0.001, -0.001, -0.001}, {box + 0.001, box + 0.001, box + 0.001});
  add_box_walls(s, box);
  SplitMix64 rng(11);
  const double spacing = 2.6e-3;
  for (double x = spacing / 2; x < box; x += spacing)
    for (double y = spacing / 2; y < box; y += spacing)
      for (double z = spacing / 2; z < box; z += spacing) {
        const Quat<double> q = normalized(Quat<double>{rng.normal(), rng.normal(), rng.normal(), rng.normal()});
        const double a = rng.uniform() < 0.2 ? 0.0 : rng.uniform(0.3e-3, 0.8e-3);
        s.add_rod({x, y, z}, {rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)}, {rng.uniform(-50, 50), 0, rng.uniform(-50, 50)},
                  q, rng.uniform(0.5e-3, 0.6e-3), a, kDensity, 0);
      }
  return s;
}

TEST(Rods, PileGivesTheSameBitsOnOneTwoAndFourThreads) {
  std::vector<Rods> runs;
  std::int64_t contacts = 0;
  for (int threads : {1, 2, 4}) {
    omp_set_num_threads(threads);
    Rods s = rod_pile();
    s.prepare();
    for (int k = 0; k < 1500; ++k) {
      s.step();
      contacts += s.pair_contacts;
    }
    runs.push_back(std::move(s));
  }
  std::printf("rod pile: %zu particles, %lld pair points over 3 x 1500 steps; at the end %zu neighbour candidates, %lld near entries\n",
              runs[0].particles.size(), (long long)contacts, runs[0].neighbor_list().upper.size(), (long long)runs[0].near_list().size());
  EXPECT_GT(runs[0].particles.size(), std::size_t(256));
  EXPECT_GT(contacts, 0);
  for (std::size_t k = 1; k < runs.size(); ++k) {
    EXPECT_TRUE(same_bits(runs[0].particles.position, runs[k].particles.position)) << k;
    EXPECT_TRUE(same_bits(runs[0].particles.velocity, runs[k].particles.velocity)) << k;
    EXPECT_TRUE(same_bits(runs[0].particles.orientation, runs[k].particles.orientation)) << k;
    EXPECT_TRUE(same_bits(runs[0].particles.angular_momentum, runs[k].particles.angular_momentum)) << k;
    EXPECT_TRUE(same_bits(runs[0].particles.force, runs[k].particles.force)) << k;
    EXPECT_TRUE(runs[0].walls()[4].load.force == runs[k].walls()[4].load.force) << k;
  }
  omp_set_num_threads(1);
}

// g. Bad input refused with the value and the limit.
TEST(Rods, BadInputIsRefusedByName) {
  Rods s = make_rods(pair_params(1e4, 0.5), pair_params(1e4, 0.5), {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  const Quat<double> q{1, 0, 0, 0};
  const double nan = std::nan("");
  auto refused = [&](auto add) { return message_of<InputError>(add); };
  EXPECT_NE(refused([&] {
              s.add_rod({0, 0, 0}, {}, {}, q, 1e-3, -1e-3, kDensity, 0);
            }).find("half length -0.001 m must be >= 0"),
            std::string::npos);
  EXPECT_NE(refused([&] { s.add_rod({0, 0, 0}, {}, {}, q, 1e-3, nan, kDensity, 0); }).find("half length nan m"), std::string::npos);
  EXPECT_NE(refused([&] {
              s.add_rod({0, 0, 0}, {}, {}, q, 0.0, 1e-3, kDensity, 0);
            }).find("radius 0 m must be positive"),
            std::string::npos);
  EXPECT_NE(refused([&] { s.add_rod({0, 0, 0}, {}, {}, q, INFINITY, 1e-3, kDensity, 0); }).find("radius inf m"), std::string::npos);
  EXPECT_NE(refused([&] {
              s.add_rod({nan, 0, 0}, {}, {}, q, 1e-3, 1e-3, kDensity, 0);
            }).find("non-finite state: position (nan"),
            std::string::npos);
  EXPECT_NE(refused([&] {
              s.add_rod({0, 0, 0}, {}, {}, Quat<double>{1, 0, 0, 0.1}, 1e-3, 1e-3, kDensity, 0);
            }).find("has norm 1.004987562112089, not a unit quaternion (| |q| - 1 | must be <= 1e-09)"),
            std::string::npos);
  EXPECT_NE(refused([&] {
              s.add_rod({0, 0, 0}, {}, {}, q, 1e-3, 9.5e-3, kDensity, 0);
            }).find("rod length 0.021 m (2 (half length + radius)) exceeds the domain's smallest extent 0.02 m"),
            std::string::npos);
  EXPECT_EQ(s.particles.size(), 0u);
  s.add_rod({0, 0, 0}, {}, {}, q, 1e-3, 1e-3, kDensity, 0);
  s.edit_settings().dt_s = 1e-3;
  EXPECT_NE(message_of<InputError>([&] { s.prepare(); }).find("exceeds the stability limit"), std::string::npos);
}

}  // namespace
}  // namespace mixstress::testing
