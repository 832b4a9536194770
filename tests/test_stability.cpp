// The stability map's extremes (host/stability_probe.hpp, docs/stability.md):
// at the refusal limit (dt = 0.2 t_c) a pile of ~180 spheres keeps its
// energy bounded over 1e5 steps for restitution 0.1, 0.42 and 0.99 at
// stiffness x1 and x100, friction 0 and 1, rolling friction 0 and 0.5, and
// in single precision; at dt = 0.9 t_c, past every measured limit
// (0.38-0.65), it does not: the criterion can fail. Float far from the
// origin and with overlaps of 1e-8 m: bounded, or refused by name.
#include <gtest/gtest.h>

#include "host/stability_probe.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

constexpr double kRefusalLimit = 0.2;  // SimulationSettings::max_dt_fraction
constexpr std::int64_t kSteps = 100000;

TEST(Stability, BoundedAtTheRefusalLimitAndUnboundedPastTheMap) {
  omp_set_num_threads(1);
  ASSERT_EQ(SimulationSettings{}.max_dt_fraction, kRefusalLimit);
  for (double e : {0.1, 0.42, 0.99})
    for (double k : {1.0, 100.0}) {
      StabilityCase c;
      c.restitution = e, c.stiffness_scale = k;
      const StabilityOutcome at = probe_stability<double>(c, kRefusalLimit, kSteps);
      EXPECT_TRUE(at.stable) << "e " << e << " x" << k << ": energy rise " << at.energy_rise << " of the slack";
      EXPECT_EQ(at.steps_run, kSteps);
      EXPECT_GT(at.pair_contacts, std::int64_t(at.particles / 3));  // a pile in contact (its columns), not a falling cloud
      const StabilityOutcome past = probe_stability<double>(c, 0.9, kSteps);
      EXPECT_FALSE(past.stable) << "e " << e << " x" << k;
      EXPECT_LT(past.steps_run, kSteps) << "e " << e << " x" << k;  // stopped at the bound or the escape
    }
}

TEST(Stability, FrictionRollingAndSinglePrecisionBoundedAtTheRefusalLimit) {
  omp_set_num_threads(1);
  for (const auto& [mu, mu_r] : {std::pair{0.0, 0.1}, {1.0, 0.1}, {0.5, 0.0}, {0.5, 0.5}}) {
    StabilityCase c;
    c.friction = mu, c.rolling_friction = mu_r;
    const StabilityOutcome o = probe_stability<double>(c, kRefusalLimit, kSteps);
    EXPECT_TRUE(o.stable) << "mu " << mu << " mu_r " << mu_r << ": energy rise " << o.energy_rise;
  }
  const StabilityOutcome f = probe_stability<float>(StabilityCase{}, kRefusalLimit, kSteps);
  EXPECT_TRUE(f.stable) << "float: energy rise " << f.energy_rise;
  EXPECT_FALSE(probe_stability<float>(StabilityCase{}, 0.9, kSteps).stable);
}

// Single precision far from the origin: 3.9 m away (float spacing 2.6e-4
// of the smallest radius) the pile keeps its energy bounded; 10 m away
// (1.1e-3, where it went unstable before the check) the scene is refused
// by name before a step, and double precision there is stable.
TEST(Stability, SinglePrecisionFarFromTheOriginBoundedOrRefused) {
  omp_set_num_threads(1);
  StabilityCase c;
  c.offset_m = 3.9;
  const StabilityOutcome near = probe_stability<float>(c, kRefusalLimit, kSteps);
  EXPECT_TRUE(near.stable) << near.energy_rise;
  EXPECT_LT(near.energy_rise, 0.2);
  c.offset_m = 10;
  const std::string msg = message_of<InputError>([&] { probe_stability<float>(c, kRefusalLimit, kSteps); });
  EXPECT_NE(msg.find("single precision: the domain reaches 10.03 m from the origin"), std::string::npos) << msg;
  EXPECT_NE(msg.find("5e-4 of the smallest radius"), std::string::npos) << msg;
  EXPECT_TRUE(probe_stability<double>(c, kRefusalLimit, kSteps).stable);
}

// The pile at rest, precision T, stiffness scaled, raised by offset_m:
// the walls' vertical load over the weight (a mean over 5,000 steps after
// 50,000 at 0.2 t_c), the largest overlap of those steps, the pair contacts.
struct RestingPile {
  double load_over_weight = 0, largest_overlap_m = 0;
  std::int64_t pair_contacts = 0;
};
template <class T>
RestingPile resting_pile(double stiffness_scale, double offset_m) {
  StabilityCase c;
  c.stiffness_scale = stiffness_scale;
  c.offset_m = offset_m;
  Simulation<T, SpringDashpotFrictionRolling> s(2);
  stability_scene(s, c);
  double weight_N = 0;
  for (const PileSphere& p : settled_stability_pile()) {
    s.add_sphere(p.x + Vec3<double>{0, 0, offset_m}, {0, 0, 0}, {0, 0, 0}, p.r, 1300, 0);
    weight_N += 1300 * 4.0 / 3 * M_PI * p.r * p.r * p.r * 9.81;
  }
  s.edit_settings().dt_fraction_of_contact_time = kRefusalLimit;
  s.prepare();
  s.run(50000);
  s.largest_overlap_m = 0;
  double fz = 0;
  for (int k = 0; k < 5000; ++k) {
    s.step();
    fz += double(s.walls()[0].load.force.z + s.walls()[1].load.force.z);
  }
  return {-fz / 5000 / weight_N, double(s.largest_overlap_m), s.pair_contacts};
}

// Overlaps of 1e-8 m in single precision (the pile's springs softened to
// 0.26 of the reference, its deepest contact 1.01e-8 m in double): at the
// origin (float spacing ~1e-9 m there) the contacts are double's, the
// deepest overlap within 15 % (measured 8 %) and the walls carry the weight
// to 1e-4; 0.3 m away (spacing 3e-8 m, three times the overlaps) the
// contact network is no longer resolved (58 of 75 pair contacts, the
// deepest overlap 6x) though the load still balances to 1 % (measured
// 4e-4). check_precision refuses only where the integration fails; a
// resting pile in float needs the spacing at its place below its overlaps.
TEST(Stability, SinglePrecisionOverlapsOf1e8m) {
  omp_set_num_threads(1);
  const RestingPile d = resting_pile<double>(0.26, 0);
  EXPECT_NEAR(d.largest_overlap_m, 1e-8, 0.05e-8);
  EXPECT_NEAR(d.load_over_weight, 1, 1e-6);
  const RestingPile f = resting_pile<float>(0.26, 0);
  EXPECT_EQ(f.pair_contacts, d.pair_contacts);
  EXPECT_NEAR(f.largest_overlap_m, d.largest_overlap_m, 0.15 * d.largest_overlap_m);
  EXPECT_NEAR(f.load_over_weight, 1, 1e-4);
  EXPECT_EQ(resting_pile<double>(0.26, 0.3).pair_contacts, d.pair_contacts);
  const RestingPile far = resting_pile<float>(0.26, 0.3);
  EXPECT_LT(far.pair_contacts, 0.9 * double(d.pair_contacts));
  EXPECT_GT(far.largest_overlap_m, 2 * d.largest_overlap_m);
  EXPECT_NEAR(far.load_over_weight, 1, 0.01);
}

}  // namespace
}  // namespace mixstress::testing
