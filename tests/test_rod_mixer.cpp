// The rod mixer (host/rod_mixer.hpp, scenarios/rod_mixer.cpp): the
// reference fill is the rods of the fill mass, inside the vessel, clear of
// the shaft and above the blades with no overlaps; where a rod is relative
// to the blades; the fractions of where the high stresses are; and a small
// run of the binary end to end (its run file holds the rod-samples, the
// profile and the torque; the settled bed is cached and reused), with bad
// flags refused by name before any work; the pictures drawn.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "host/hdf5_file.hpp"
#include "host/rod_mixer.hpp"
#include "run_binary.hpp"
#include "scratch_dir.hpp"

namespace mixstress::testing {
namespace {

void expect_clear_fill(const RodMixerConfig& c) {
  double top = 0;
  const std::vector<RodPlacement> rods = place_rods_in_vessel(c, top);
  const double r = c.radius_m(), a = c.half_length_m(), gap = 0.05 * c.diameter_m, R = c.geometry.vessel_radius_m;
  std::printf("AR %.0f: %zu rods of %.4g kg (fill %.4g kg), layer up to %.1f mm\n", c.aspect_ratio, rods.size(), c.rod_mass_kg(),
              c.fill_mass_kg, top * 1e3);
  EXPECT_EQ(rods.size(), c.rod_count());
  if (c.aspect_ratio == 3) {
    EXPECT_EQ(rods.size(), std::size_t(1886));  // 0.16 kg / (1500 kg/m^3 x 5.655e-8 m^3)
  }
  int bad = 0, overlaps = 0;
  for (std::size_t i = 0; i < rods.size(); ++i) {
    const Vec3<double> e = rotate(rods[i].orientation, Vec3<double>{0, 0, 1});
    for (int k = 0; k <= 20; ++k) {  // points along the axis
      const Vec3<double> p = rods[i].centre + (-a + 2 * a * k / 20) * e;
      const double rho = std::hypot(p.x, p.y);
      bad += rho + r + gap > R * (1 + 1e-12) || rho < c.geometry.shaft_radius_m + r + gap * (1 - 1e-9) ||
             p.z - r < c.geometry.blade_top_m || p.z + r > top;
    }
    for (std::size_t j = i + 1; j < rods.size(); ++j)
      overlaps += capsules_within(rods[i].centre, e, a, r, rods[j].centre, rotate(rods[j].orientation, Vec3<double>{0, 0, 1}), a, r,
                                  gap * (1 - 1e-9));
  }
  EXPECT_EQ(bad, 0) << c.aspect_ratio;
  EXPECT_EQ(overlaps, 0) << c.aspect_ratio;
}

// The reference fill, the sphere check (AR 1) and the longest rods of the
// study (AR 6).
TEST(RodMixer, FillIsClearOfEverything) {
  for (double ar : {3.0, 1.0, 6.0}) {
    RodMixerConfig c;
    c.aspect_ratio = ar;
    expect_clear_fill(c);
  }
}

// Blade 1's face on +x at impeller angle 0: a rod just anticlockwise of it
// is just ahead (the turning direction), one just clockwise is at the far
// end of the sector; the impeller's turn moves the frame.
TEST(RodMixer, VesselPlaceIsAheadOfTheBladeBehind) {
  EXPECT_NEAR(vessel_place({0.03, 0.001, 0.01}, 0, 4).ahead_rad, std::atan2(0.001, 0.03), 1e-12);
  EXPECT_NEAR(vessel_place({0.03, -0.001, 0.01}, 0, 4).ahead_rad, M_PI / 2 - std::atan2(0.001, 0.03), 1e-12);
  EXPECT_NEAR(vessel_place({0, 0.03, 0.01}, M_PI / 2 - 0.1, 4).ahead_rad, 0.1, 1e-12);
  EXPECT_NEAR(vessel_place({0, 0.03, 0.02}, 0, 4).r_m, 0.03, 1e-15);
  // Fractions: two of four samples high, one of them in the base layer.
  std::vector<RodStressPeak> peaks(4);
  std::vector<VesselPlace> places{{0.04, 0.001, 0.1}, {0.01, 0.01, 1.0}, {0.04, 0.01, 0.1}, {0.01, 0.001, 1.2}};
  const double stress[4] = {5, 1, 6, 2};
  for (int k = 0; k < 4; ++k) peaks[std::size_t(k)].stress_Pa = stress[k];
  const StressPlaces s = stress_places(peaks, places, 3, rod_mixer_geometry(), 3e-3);
  EXPECT_EQ(s.high, 2);
  EXPECT_DOUBLE_EQ(s.base_high, 0.5);
  EXPECT_DOUBLE_EQ(s.front_high, 1.0);
  EXPECT_DOUBLE_EQ(s.outer_high, 1.0);
  EXPECT_DOUBLE_EQ(s.base_all, 0.5);
  EXPECT_DOUBLE_EQ(s.outer_all, 0.5);
}

// 59 rods, fast and short: the run file's rod-samples are the rods times
// the samples, every stress finite and >= 0, the profile's centre-plane
// row at s/L = 0; a second run reuses the settled bed and gives the same
// run file's numbers.
TEST(RodMixer, SmallRunWritesItsFileAndReusesTheSettledBed) {
  const auto dir = scratch_dir("rod_mixer");
  const std::string args =
      "--fill-kg 0.005 --rpm 120 --settle-max-s 0.12 --ke-per-rod-J 1e-7 --max-spinup-rev 0.5 --measured-rev 0.05 --sample-ms 2";
  const Outcome a = run(MIXSTRESS_ROD_MIXER, args + " --output a.h5", dir);
  ASSERT_EQ(a.rc, 0) << a.out << a.err;
  for (const char* png : {"a_rods.png", "a_rods_top.png", "a_loads.png", "a_weibull.png"})
    EXPECT_GT(std::filesystem::file_size(dir / "a_pictures" / png), 10000u) << png;
  EXPECT_TRUE(contains(a.out, "settled bed saved to rod_mixer_settled.h5")) << a.out;
  EXPECT_TRUE(contains(a.out, "Weibull fit")) << a.out;
  const Outcome b = run(MIXSTRESS_ROD_MIXER, args + " --output b.h5 --no-pictures", dir);
  ASSERT_EQ(b.rc, 0) << b.out << b.err;
  EXPECT_TRUE(contains(b.out, "settled bed loaded from rod_mixer_settled.h5")) << b.out;
  const h5::File fa = h5::File::open((dir / "a.h5").string()), fb = h5::File::open((dir / "b.h5").string());
  const std::int64_t rods = fa.read_scalar<std::int64_t>("/rods");
  const std::size_t samples = fa.rows("/torque"), n = fa.rows("/rod_stress/peaks");
  std::printf("%lld rods, %zu samples, %zu rod-samples\n", (long long)rods, samples, n);
  EXPECT_EQ(rods, 59);
  EXPECT_GT(samples, 5u);
  EXPECT_EQ(n, std::size_t(rods) * samples);
  std::vector<double> pa(n * 15), pb(n * 15);
  fa.read("/rod_stress/peaks", pa.data(), n, 15);
  fb.read("/rod_stress/peaks", pb.data(), n, 15);
  for (std::size_t k = 0; k < n; ++k) EXPECT_TRUE(std::isfinite(pa[k * 15 + 2]) && pa[k * 15 + 2] >= 0) << k;
  EXPECT_EQ(pa, pb);
  // The sidecar: every DataItem names a dataset of a.h5 with the rods' rows.
  const std::string xmf = slurp(dir / "a.xmf");
  std::size_t items = 0;
  for (std::size_t at = xmf.find("a.h5:"); at != std::string::npos; at = xmf.find("a.h5:", at + 1), ++items) {
    const std::string path = xmf.substr(at + 5, xmf.find('<', at) - at - 5);
    ASSERT_TRUE(fa.has(path)) << path;
    EXPECT_EQ(fa.rows(path), std::size_t(rods)) << path;
  }
  EXPECT_EQ(items, 6u);
  std::vector<double> prof(21 * 5);
  fa.read("/rod_stress/profile", prof.data(), 21, 5);
  EXPECT_NEAR(prof[10 * 5], 0, 1e-15);
  // Stopped after 4 samples (exit 130, the checkpoint beside the output),
  // resumed: the same rod-samples and torque to the bit; the checkpoint
  // is removed at the end.
  const Outcome c = run(MIXSTRESS_ROD_MIXER, args + " --output c.h5 --no-pictures --stop-after-samples 4", dir);
  ASSERT_EQ(c.rc, 130) << c.out << c.err;
  ASSERT_TRUE(std::filesystem::exists(dir / "c.checkpoint.h5"));
  const Outcome again = run(MIXSTRESS_ROD_MIXER, args + " --output c.h5 --no-pictures", dir);
  EXPECT_NE(again.rc, 0);
  EXPECT_TRUE(contains(again.err, "--resume c.checkpoint.h5")) << again.err;
  const Outcome d = run(MIXSTRESS_ROD_MIXER, args + " --output c.h5 --no-pictures --resume c.checkpoint.h5", dir);
  ASSERT_EQ(d.rc, 0) << d.out << d.err;
  EXPECT_TRUE(contains(d.out, "resumed from c.checkpoint.h5")) << d.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "c.checkpoint.h5"));
  const h5::File fc = h5::File::open((dir / "c.h5").string());
  ASSERT_EQ(fc.rows("/rod_stress/peaks"), n);
  std::vector<double> pc(n * 15), ta(samples * 2), tc(samples * 2);
  fc.read("/rod_stress/peaks", pc.data(), n, 15);
  EXPECT_EQ(pa, pc);
  fa.read("/torque", ta.data(), samples, 2);
  fc.read("/torque", tc.data(), samples, 2);
  EXPECT_EQ(ta, tc);
}

TEST(RodMixer, BadFlagsAreRefusedByName) {
  const auto dir = scratch_dir("rod_mixer_bad");
  for (const auto& [args, needle] : std::vector<std::pair<std::string, std::string>>{{"--aspect-ratio 0.5", "--aspect-ratio"},
                                                                                     {"--fill-kg nan", "--fill-kg"},
                                                                                     {"--rpm -3", "--rpm"},
                                                                                     {"--sections 20", "sections = 20"},
                                                                                     {"--aspect-ratio 14", "do not fit"},
                                                                                     {"--fill-kg 1e-9", "less than one rod"},
                                                                                     {"--bogus 1", "--bogus"}}) {
    const Outcome o = run(MIXSTRESS_ROD_MIXER, args, dir);
    EXPECT_NE(o.rc, 0) << args;
    EXPECT_TRUE(contains(o.out + o.err, needle)) << args << ": " << o.out << o.err;
    EXPECT_EQ(files_left(dir), 0) << args;
  }
}

}  // namespace
}  // namespace mixstress::testing
