// Tangential history off (kernels/linear_slots.hpp, CoulombSlip): the
// pointwise law against its closed form, a sliding sphere against rigid-body
// mechanics, the stirred bed on 1 and 2 threads and across a save, and the
// scene key that chooses it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "host/bed_checks.hpp"
#include "host/bed_config_file.hpp"
#include "host/bed_run_state.hpp"
#include "host/state_file.hpp"
#include "mixer_fixture.hpp"
#include "scratch_dir.hpp"

namespace mixstress::testing {
namespace {

using Slip = SpringDashpotSlipRolling;

// |F_t| = min(mu |F_n|, c_t |v_t|) against -v_t, c_t = 2 zeta sqrt(k_t m_eff);
// nothing at rest, and no history touched.
TEST(CoulombSlip, PointwiseLawIsTheCappedDashpot) {
  const MaterialPair p = pair_params(1e5, 0.42, 0.5, 0, 0.8);
  const auto c = Slip::derive<double>(Slip::take(p));
  const double zeta = damping_ratio_from_restitution(0.42), m_eff = 2e-5, fn = 0.01;
  const double c_t = 2 * zeta * std::sqrt(0.8e5 * m_eff);
  ContactState<double> s{};
  s.n = {0, 0, 1};
  s.sqrt_m_eff = std::sqrt(m_eff);
  for (const double v : {0.0, 1e-4, 1e-2, 1.0}) {
    s.v_t = {0.6 * v, -0.8 * v, 0};
    Vec3<double> xi{1, 2, 3};
    const Vec3<double> ft = CoulombSlip::force(c.tangential, s, fn, xi);
    const double expected = std::min(0.5 * fn, c_t * v);
    EXPECT_NEAR(norm(ft), expected, 1e-15 + 1e-12 * expected) << "v_t " << v;
    if (v > 0) {
      EXPECT_NEAR(dot(ft, s.v_t) / (norm(ft) * v), -1.0, 1e-12) << "v_t " << v;
    }
    EXPECT_EQ(xi.x, 1.0);
    EXPECT_EQ(xi.z, 3.0);
  }
  // Both regimes were met: the cap (1 m/s) and the dashpot below it.
  EXPECT_LT(c_t * 1e-4, 0.5 * fn);
  EXPECT_GT(c_t * 1.0, 0.5 * fn);
  static_assert(!Slip::has_history);
}

// A sphere sliding without spin on a plane: decelerated by mu g until it
// rolls at 5/7 v0 after 2 v0 / (7 mu g), as with the spring (test_friction).
TEST(CoulombSlip, SlidingSphereReachesRollingAtFiveSevenths) {
  omp_set_num_threads(1);
  constexpr double kG = 9.81, kR = 1.5e-3, kKn = 4.5e5, v0 = 1.0, mu = 0.5;
  auto s = make_sim<double, Slip>(pair_params(1.2e5, 0.42, mu), pair_params(kKn, 0.42, mu), {-1, -0.01, -0.001}, {1, 0.01, 0.01});
  s.edit_settings().dt_fraction_of_contact_time = 0.02;
  s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_sphere({0, 0, kR - sphere_mass(kR) * kG / kKn}, {v0, 0, 0}, {0, 0, 0}, kR, kDensity, 0);
  s.prepare();
  expect_rolling_at_five_sevenths(s, v0, mu, kR, kG, "Coulomb slip");
}

struct Final {
  std::vector<Vec3<double>> x, w;
  double torque_z;
};
Final final_of(const Simulation<double, Slip>& s) {
  return {s.particles.position, s.particles.angular_velocity, double(s.body_load(0).torque.z)};
}

// The stirred bed with slip: the same bits on 1 and 2 threads and after a
// save and load half way; and not the history model's bits.
TEST(CoulombSlip, StirredBedIsBitwiseAcrossThreadsAndASave) {
  const std::string path = (scratch_dir("coulomb_slip") / "state.h5").string();
  omp_set_num_threads(1);
  auto one = small_mixer<Slip>(1500, 200);
  one.run(4000);
  save_state(one, path, "slip-test");
  one.run(4000);
  omp_set_num_threads(2);
  auto two = small_mixer<Slip>(1500, 200);
  two.run(8000);
  auto resumed = small_mixer<Slip>(0, 200);
  load_state(resumed, path, "slip-test");
  resumed.run(4000);
  std::filesystem::remove(path);
  const Final a = final_of(one), b = final_of(two), c = final_of(resumed);
  EXPECT_NE(a.torque_z, 0.0);
  EXPECT_GT(one.neighbor_list().builds, 1);
  for (const Final* f : {&b, &c}) {
    EXPECT_TRUE(same_bits(a.x, f->x));
    EXPECT_TRUE(same_bits(a.w, f->w));
    EXPECT_EQ(a.torque_z, f->torque_z);
  }
  auto history = small_mixer(1500, 200);
  history.run(8000);
  EXPECT_FALSE(same_bits(a.x, history.particles.position));
}

// contact.tangential: "history" (the default, absent from the keys, so the
// caches made before the choice stay valid) or "slip" (in the run's and the
// settled bed's keys); linear only; anything else refused by name.
TEST(CoulombSlip, SceneKeyChoosesItAndIsInTheKeys) {
  const auto dir = scratch_dir("coulomb_slip_keys");
  const auto apply = [&](const std::string& text, BedConfig& c) {
    std::ofstream(dir / "scene.toml") << text;
    apply_scene_file((dir / "scene.toml").string(), c);
  };
  BedConfig history, slip;
  apply("[contact]\ntangential = \"history\"\n", history);
  apply("[contact]\ntangential = \"slip\"\n", slip);
  EXPECT_EQ(slip.contacts.tangential, "slip");
  EXPECT_EQ(run_key(history), run_key(BedConfig{}));
  EXPECT_EQ(settled_bed_key(history), settled_bed_key(BedConfig{}));
  for (const std::string& key : {run_key(slip), settled_bed_key(slip)}) EXPECT_NE(key.find(" contact.tangential=slip"), std::string::npos);
  const bool is_slip = with_bed_model(slip.contacts, [](auto m) { return std::is_same_v<typename decltype(m)::type, Slip>; });
  const bool is_default = with_bed_model(history.contacts, [](auto m) { return std::is_same_v<typename decltype(m)::type, BedModel>; });
  EXPECT_TRUE(is_slip);
  EXPECT_TRUE(is_default);
  for (const auto& [text, needle] : std::vector<std::pair<std::string, std::string>>{
           {"[contact]\ntangential = \"none\"\n", "contact.tangential = \"none\" must be \"history\" or \"slip\""},
           {"[contact]\ntangential = 1\n", "contact.tangential = a value that is not a string"},
           {"[contact]\ntangential = \"slip\"\nmodel = \"hertz-mindlin\"\n",
            "contact.tangential = \"slip\" applies to contact.model = \"linear\" only"},
           {"[contact]\ntangential = \"slip\"\nrestitution = 1\n",
            "contact.tangential = \"slip\" with contact.restitution = 1: the slip law is the tangential dashpot"}}) {
    const std::string& scene = text;  // (a structured binding is not captured by C++17 lambdas)
    const std::string m = message_of<InputError>([&] {
      BedConfig c;
      apply(scene, c);
      validate_bed_config(c);
    });
    EXPECT_NE(m.find(needle), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace mixstress::testing
