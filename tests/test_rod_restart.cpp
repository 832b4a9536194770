// A rod scene (host/rod_simulation.hpp) saved half way to a state file
// (host/state_file.hpp, as the spheres' test_restart) and resumed into a
// freshly built scene ends bitwise where the uninterrupted run ends: every
// particle array (positions, velocities, orientations, angular momenta,
// forces, torques, ids, ...) and every wall piece's load, across neighbour
// rebuilds after the resume, on 2 threads and on 1.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "host/rod_simulation.hpp"
#include "host/state_file.hpp"
#include "scratch_dir.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

using Model = SpringDashpotFriction;
using Rods = RodSimulation<double, Model>;

const double kDrum = 8e-3;  // m, radius of the fixed drum

// A drum (a fixed cylinder and floor) with a blade turning about its axis
// at 30 rad/s, into which a lattice of rods of mixed aspect ratio (a / r
// from 0, spheres, to 1.6) falls, friction on. At the save, 23 ms in, they
// touch each other at 23 points and the walls at 48; the blade strikes
// rods after it. Without particles (fill = false): the scene a saved
// state is loaded into.
Rods stirred_rods(bool fill = true, double friction = 0.3) {
  Rods s(2);
  s.table.set(0, 0, pair_params(1e4, 0.3, friction + 0.1 * (friction > 0)));
  s.table.set(0, 1, pair_params(1e4, 0.3, friction));
  s.table.set(1, 1, pair_params(1e4, 0.3, friction));
  s.set_domain({-kDrum - 1e-3, -kDrum - 1e-3, -1e-3}, {kDrum + 1e-3, kDrum + 1e-3, 0.02});
  s.add_wall("drum", CylinderInsideWall<double>{kDrum}, 1);
  s.add_wall("floor", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  const int blade = s.add_body("blade", 30);
  s.add_wall("blade", RectanglePrism<double>::make(RectangleShape<double>::make(0.0, -0.8 * kDrum, 0.8 * kDrum, 0.6e-3), 0, 3e-3), 1,
             blade);
  if (!fill) return s;
  SplitMix64 rng(7);
  const double spacing = 2.2e-3;
  for (double z = 4.5e-3; z < 0.0185; z += spacing)
    for (double x = -kDrum + spacing; x < kDrum - spacing; x += spacing)
      for (double y = -kDrum + spacing; y < kDrum - spacing; y += spacing) {
        if (x * x + y * y > (kDrum - spacing) * (kDrum - spacing)) continue;
        const Quat<double> q = normalized(Quat<double>{rng.normal(), rng.normal(), rng.normal(), rng.normal()});
        const double r = rng.uniform(0.45e-3, 0.55e-3), a = rng.uniform() < 0.25 ? 0.0 : rng.uniform(0.2, 1.6) * r;
        s.add_rod({x, y, z}, {rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-1.5, -1)},
                  {rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-30, 30)}, q, r, a, kDensity, 0);
      }
  return s;
}

// The names of the particle arrays whose bits differ between a and b.
std::vector<std::string> differing_arrays(Rods& a, Rods& b) {
  std::vector<const void*> a_fields;
  a.particles.for_each_named_field([&](const char*, auto& field) { a_fields.push_back(&field); });
  std::vector<std::string> differ;
  std::size_t k = 0;
  b.particles.for_each_named_field([&](const char* name, auto& field) {
    using F = std::decay_t<decltype(field)>;
    if (!same_bits(*static_cast<const F*>(a_fields[k++]), field)) differ.push_back(name);
  });
  return differ;
}

bool same_load(const WallLoad<double>& a, const WallLoad<double>& b) {
  return a.force == b.force && a.torque == b.torque && a.contacts == b.contacts;
}

// friction: the scene's; 0 leaves every spring zero, so the touching flags
// survive the save only as touching points (stash_history_rows).
void check_resume(double friction) {
  omp_set_num_threads(2);
  const std::string path = (scratch_dir("rod_restart") / "rods.h5").string();
  const std::int64_t more_steps = 5000;
  Rods full = stirred_rods(true, friction);
  full.run(50000);
  // Saved once the pairs carry history: how many touch at a given step of
  // the falling pile depends on the compiler's rounding (GCC's portable
  // build had 8 at step 50000, Clang's 23).
  for (int k = 0; k < 20000 && full.pair_contacts <= 10; ++k) full.step();
  const std::int64_t first_steps = full.step_count;
  Rods first = full;  // the state at the save; the original runs on untouched
  const std::int64_t pair_points_at_save = full.pair_contacts;
  std::int64_t wall_points_at_save = 0;
  for (const auto& w : full.walls()) wall_points_at_save += w.load.contacts;
  const std::int64_t builds_at_save = full.neighbor_list().builds;
  std::int64_t blade_points = 0;  // over the continuation
  for (std::int64_t k = 0; k < more_steps; ++k) {
    full.step();
    blade_points += full.walls()[2].load.contacts;
  }

  save_state(first, path, "rod-restart-test");
  std::vector<Rods> resumed;
  for (int threads : {2, 1}) {
    omp_set_num_threads(threads);
    Rods r = stirred_rods(false, friction);
    load_state(r, path, "rod-restart-test");
    EXPECT_EQ(r.step_count, first_steps);
    const std::int64_t builds_at_load = r.neighbor_list().builds;
    r.run(more_steps);
    EXPECT_EQ(r.neighbor_list().builds - builds_at_load, full.neighbor_list().builds - builds_at_save) << threads << " threads";
    resumed.push_back(std::move(r));
  }
  omp_set_num_threads(1);
  std::printf(
      "rod restart: %zu particles; at the save %lld pair points, %lld wall points; after it %lld neighbour builds, %lld blade points\n",
      full.particles.size(), (long long)pair_points_at_save, (long long)wall_points_at_save,
      (long long)(full.neighbor_list().builds - builds_at_save), (long long)blade_points);
  // The state carried history of both kinds, and the continuation rebuilt.
  EXPECT_GT(full.particles.size(), std::size_t(100));
  EXPECT_GT(pair_points_at_save, 10);
  EXPECT_GT(wall_points_at_save, 20);
  EXPECT_GT(full.neighbor_list().builds - builds_at_save, 2);
  EXPECT_GT(blade_points, 0);  // the turning blade struck rods
  for (std::size_t k = 0; k < resumed.size(); ++k) {
    Rods& r = resumed[k];
    EXPECT_EQ(r.step_count, full.step_count);
    EXPECT_EQ(r.time_s, full.time_s);
    const std::vector<std::string> differ = differing_arrays(r, full);
    EXPECT_TRUE(differ.empty()) << "resume " << k << ": " << differ.size() << " arrays differ, the first " << differ.front();
    for (std::size_t w = 0; w < full.walls().size(); ++w)
      EXPECT_TRUE(same_load(r.walls()[w].load, full.walls()[w].load)) << "resume " << k << ", wall " << full.walls()[w].name;
    EXPECT_EQ(r.bodies()[0].angle_rad, full.bodies()[0].angle_rad);
  }
  std::filesystem::remove(path);
}

TEST(RodRestart, ResumedRunIsBitwiseIdentical) { check_resume(0.3); }
TEST(RodRestart, FrictionlessResumedRunIsBitwiseIdentical) { check_resume(0.0); }

}  // namespace
}  // namespace mixstress::testing
