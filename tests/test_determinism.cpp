// The same run on 1, 2 and 4 threads (4 oversubscribes this machine) gives
// bitwise identical particle states and impeller loads.
#include <gtest/gtest.h>

#include <cstring>

#include "mixer_fixture.hpp"

namespace mixstress::testing {
namespace {

struct Final {
  std::vector<Vec3<double>> x, v, w;
  std::vector<std::int32_t> id;
  double torque_z;
  std::int64_t near_builds;
};

Final run_on(int threads, double near_shell_fraction = 0.1) {
  omp_set_num_threads(threads);
  auto s = small_mixer(1500, 200);  // faster impeller: more contacts and sliding in a short run
  s.settings.near_shell_fraction = near_shell_fraction;
  s.run(6000);
  return {s.particles.position, s.particles.velocity, s.particles.angular_velocity, s.particles.id,
          double(s.body_load(0).torque.z), s.near_list().builds};
}

TEST(Determinism, BitwiseIdenticalForOneTwoAndFourThreads) {
  const Final one = run_on(1);
  // The run must have moved things, or the comparison proves nothing.
  double moved = 0;
  for (const auto& v : one.v) moved = std::max(moved, norm(v));
  EXPECT_GT(moved, 0.1);
  for (int threads : {2, 4}) {
    const Final other = run_on(threads);
    EXPECT_TRUE(same_bits(one.id, other.id)) << threads << " threads: different order";
    EXPECT_TRUE(same_bits(one.x, other.x)) << threads << " threads: positions differ";
    EXPECT_TRUE(same_bits(one.v, other.v)) << threads << " threads: velocities differ";
    EXPECT_TRUE(same_bits(one.w, other.w)) << threads << " threads: angular velocities differ";
    EXPECT_EQ(std::memcmp(&one.torque_z, &other.torque_z, sizeof(double)), 0) << threads << " threads: torque differs";
  }
}

// The near list only narrows the pairs that are tested: a thin shell (many
// near rebuilds) and a shell as wide as the skin (near list = neighbour
// list) give the same bits.
TEST(Determinism, BitwiseIndependentOfTheNearShell) {
  const Final wide = run_on(1, 1.0);
  const Final thin = run_on(1, 0.01);
  // The thin shell must really have been rebuilt often, or this proves nothing.
  EXPECT_GT(thin.near_builds, 10 * wide.near_builds);
  std::printf("near builds: %lld (shell 0.01 skin), %lld (shell = skin)\n", static_cast<long long>(thin.near_builds),
              static_cast<long long>(wide.near_builds));
  EXPECT_TRUE(same_bits(wide.id, thin.id));
  EXPECT_TRUE(same_bits(wide.x, thin.x));
  EXPECT_TRUE(same_bits(wide.v, thin.v));
  EXPECT_TRUE(same_bits(wide.w, thin.w));
  EXPECT_EQ(std::memcmp(&wide.torque_z, &thin.torque_z, sizeof(double)), 0);
}

}  // namespace
}  // namespace mixstress::testing
