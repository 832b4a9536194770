// Bad input is refused with a message that names the value and the limit.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>

#include "host/text_file.hpp"
#include "mixer_fixture.hpp"
#include "scratch_dir.hpp"

namespace mixstress::testing {
namespace {

auto base_sim() {
  auto s = make_sim<double, SpringDashpotFriction>(pair_params(1.2e5, 0.42, 0.5), pair_params(4.5e5, 0.42, 0.5), {-0.01, -0.01, 0},
                                                   {0.01, 0.01, 0.02});
  s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  return s;
}

TEST(InputErrors, NegativeRadius) {
  auto s = base_sim();
  const auto m = message_of<InputError>([&] { s.add_sphere({0, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, -0.001, kDensity, 0); });
  EXPECT_NE(m.find("radius -0.001 m"), std::string::npos) << m;
}

TEST(InputErrors, ZeroMass) {
  auto s = base_sim();
  const auto m = message_of<InputError>([&] { s.add_sphere({0, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, 0.001, 0.0, 0); });
  EXPECT_NE(m.find("mass 0 kg"), std::string::npos) << m;
}

TEST(InputErrors, UnknownMaterial) {
  auto s = base_sim();
  const auto m = message_of<InputError>([&] { s.add_sphere({0, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, 0.001, kDensity, 7); });
  EXPECT_NE(m.find("unknown material 7"), std::string::npos) << m;
  EXPECT_NE(m.find("0..1"), std::string::npos) << m;
}

TEST(InputErrors, NaNVelocity) {
  auto s = base_sim();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto m = message_of<InputError>([&] { s.add_sphere({0, 0, 0.005}, {nan, 0, 0}, {0, 0, 0}, 0.001, kDensity, 0); });
  EXPECT_NE(m.find("velocity (nan, 0, 0)"), std::string::npos) << m;
}

TEST(InputErrors, PositionOutsideDomain) {
  auto s = base_sim();
  const auto m = message_of<InputError>([&] { s.add_sphere({0.5, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, 0.001, kDensity, 0); });
  EXPECT_NE(m.find("position (0.5, 0, 0.005) m is outside the domain"), std::string::npos) << m;
}

TEST(InputErrors, TimeStepAboveStabilityLimitNamesBoth) {
  auto s = base_sim();
  s.add_sphere({0, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, 0.001, kDensity, 0);
  const double tc = s.contact_time().contact_time_s;
  s.edit_settings().dt_s = 0.3 * tc;
  const auto m = message_of<InputError>([&] { s.prepare(); });
  EXPECT_NE(m.find(fmt::format("time step {:.4g} s exceeds the stability limit {:.4g} s", 0.3 * tc, 0.2 * tc)), std::string::npos) << m;
  EXPECT_NE(m.find(fmt::format("contact time {:.4g} s", tc)), std::string::npos) << m;
  // Forcing it is allowed.
  s.edit_settings().force_dt = true;
  EXPECT_NO_THROW(s.prepare());
}

TEST(InputErrors, ParticleLeavingTheDomainDuringTheRunNamesIdAndPosition) {
  omp_set_num_threads(1);
  auto s = base_sim();
  s.add_sphere({0, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, 0.001, kDensity, 0);
  s.add_sphere({0.005, 0, 0.005}, {30, 0, 0}, {0, 0, 0}, 0.001, kDensity, 0);  // no side walls: it flies out
  const auto m = message_of<RunError>([&] { s.run(100000); });
  EXPECT_NE(m.find("particle 1 left the domain"), std::string::npos) << m;
  EXPECT_NE(m.find("position (0.01"), std::string::npos) << m;
}

TEST(InputErrors, NaNDuringTheRunIsCaught) {
  omp_set_num_threads(1);
  auto s = base_sim();
  s.add_sphere({0, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, 0.001, kDensity, 0);
  s.prepare();
  s.particles.velocity[0].z = std::numeric_limits<double>::quiet_NaN();
  const auto m = message_of<RunError>([&] { s.step(); });
  EXPECT_NE(m.find("position (0, 0, nan)"), std::string::npos) << m;
}

TEST(InputErrors, HistoryOverflowIsAnError) {
  omp_set_num_threads(1);
  auto s = base_sim();
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().history_slots = 2;
  // Particle 0 (smallest id) spins against three larger-id neighbours at once,
  // so all three contacts carry tangential history.
  s.add_sphere({0, 0, 0.005}, {0, 0, 0}, {50, 60, 70}, 0.001, kDensity, 0);
  s.add_sphere({0.00199, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, 0.001, kDensity, 0);
  s.add_sphere({-0.00199, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, 0.001, kDensity, 0);
  s.add_sphere({0, 0.00199, 0.005}, {0, 0, 0}, {0, 0, 0}, 0.001, kDensity, 0);
  s.prepare();
  s.step();
  const auto m = message_of<RunError>([&] { s.rebuild(); });  // the history moves to the slots here
  EXPECT_NE(m.find("particle 0 has more than 2 contacts"), std::string::npos) << m;
}

TEST(InputErrors, MixerGeometry) {
  MixerGeometry g;
  g.tip_radius_m = 0.05;
  const auto m = message_of<InputError>([&] { validate(g); });
  EXPECT_NE(m.find("tip radius 0.05 m must be below the vessel radius 0.047 m"), std::string::npos) << m;
  // The pinching band of the spec is flagged: a flat blade to r = 45 mm,
  // 3 mm thick, leaves 47 - hypot(45, 1.5) = 1.98 mm for 3 mm spheres.
  g.blade = BladeShape::flat;
  g.tip_radius_m = 0.045;
  const auto w = clearance_warnings(g, 0.0015, 0.003);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("tip-vessel wall clearance 1.98 mm"), std::string::npos) << w[0];
  EXPECT_TRUE(clearance_warnings(MixerGeometry::reference(), 0.0015, 0.003).empty());
}

// A table is written whole (through NAME.part, renamed) or not at all,
// with an error naming the path.
TEST(InputErrors, TableWrittenWholeOrNotAtAll) {
  const auto dir = scratch_dir("text_file");
  const std::string path = (dir / "table.csv").string();
  write_text_file(path, "a,b\n1,2\n");
  write_text_file(path, "a,b\n3,4\n");  // replaces
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "a,b\n3,4\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  const std::string missing = (dir / "no-such-dir" / "table.csv").string();
  const auto m = message_of<InputError>([&] { write_text_file(missing, "x\n"); });
  EXPECT_NE(m.find("cannot write " + missing), std::string::npos) << m;
  EXPECT_FALSE(std::filesystem::exists(missing));
  EXPECT_FALSE(std::filesystem::exists(missing + ".part"));
}

}  // namespace
}  // namespace mixstress::testing
