// The stability map's extremes (host/stability_probe.hpp, docs/stability.md):
// at the refusal limit (dt = 0.2 t_c) a pile of ~180 spheres keeps its
// energy bounded over 1e5 steps for restitution 0.1, 0.42 and 0.99 at
// stiffness x1 and x100, friction 0 and 1, rolling friction 0 and 0.5, and
// in single precision; at dt = 0.9 t_c, past every measured limit
// (0.38-0.65), it does not: the criterion can fail.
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

}  // namespace
}  // namespace mixstress::testing
