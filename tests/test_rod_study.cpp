// The parametric study's plan (host/rod_study.hpp): one factor at a time
// around the reference, the reference's value of a factor from [reference]
// or the flag's default, the cases' flags; bad study files refused by
// name. And the maps of where the high stresses are
// (host/rod_stress_map.hpp): each rod-sample in its bin, the high fraction,
// thin bins empty.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "host/rod_stress_map.hpp"
#include "host/rod_study.hpp"
#include "scratch_dir.hpp"

namespace mixstress::testing {
namespace {

const std::map<std::string, std::string> kDefaults{{"rpm", "30"}, {"friction", "0.3"}, {"fill-kg", "0.16"}, {"measured-rev", "2"}};

std::string default_of(const std::string& k) {
  const auto it = kDefaults.find(k);
  if (it == kDefaults.end()) throw InputError("unknown key '" + k + "'");
  return it->second;
}

RodStudyPlan plan_of(const std::string& text) {
  const auto dir = scratch_dir("rod_study");
  std::ofstream(dir / "s.toml") << text;
  return read_rod_study((dir / "s.toml").string(), default_of);
}

TEST(RodStudy, OneFactorAtATimeAroundTheReference) {
  const RodStudyPlan p = plan_of("[reference]\nmeasured-rev = 1\nfriction = 0.6\n[factors]\nrpm = [15, 30, 60]\nfriction = [0.1, 0.6]\n");
  ASSERT_EQ(p.cases.size(), 4u);  // the reference, rpm 15 and 60 (30 is the reference's), friction 0.1 (0.6 is)
  EXPECT_EQ(p.cases[0].name, "reference");
  EXPECT_EQ(p.cases[0].args, (std::vector<std::string>{"--measured-rev=1", "--friction=0.6"}));
  EXPECT_EQ(p.cases[1].name, "rpm_15");
  EXPECT_EQ(p.cases[1].args, (std::vector<std::string>{"--measured-rev=1", "--friction=0.6", "--rpm=15"}));
  EXPECT_EQ(p.cases[2].name, "rpm_60");
  EXPECT_EQ(p.cases[3].name, "friction_0.1");
  EXPECT_EQ(p.cases[3].args, (std::vector<std::string>{"--measured-rev=1", "--friction=0.1"}));  // the factor replaces the reference's
  EXPECT_EQ(p.reference_value.at("rpm"), 30);                                                    // the default
  EXPECT_EQ(p.reference_value.at("friction"), 0.6);                                              // from [reference]
  EXPECT_EQ(p.factors, (std::vector<std::string>{"rpm", "friction"}));
}

TEST(RodStudy, BadFilesAreRefusedByName) {
  for (const auto& [text, needle] :
       std::vector<std::pair<std::string, std::string>>{{"[reference]\nbogus = 1\n[factors]\nrpm = [1]\n", "unknown key 'bogus'"},
                                                        {"[factors]\nbogus = [1]\n", "unknown key 'bogus'"},
                                                        {"[reference]\nrpm = 30\n", "no [factors]"},
                                                        {"[factors]\nrpm = []\n", "factors.rpm must be a non-empty array"},
                                                        {"[factors]\nrpm = [1, \"x\"]\n", "factors.rpm must hold finite numbers"},
                                                        {"[factors]\nrpm = [nan]\n", "factors.rpm must hold finite numbers"},
                                                        {"[other]\nrpm = 1\n", "'other' is neither"},
                                                        {"[factors]\nrpm = [1\n", "line"}}) {
    try {
      plan_of(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << text << ": " << e.what();
    }
  }
}

// Rod-samples placed by hand: each lands in its bin, the high ones counted;
// a bin with fewer than the minimum is empty (NaN).
TEST(RodStressMap, EachRodSampleInItsBin) {
  const MixerGeometry g = rod_mixer_geometry();  // R = 47 mm, 4 blades (90 deg sectors)
  const double d = 3e-3, R = g.vessel_radius_m;
  std::vector<RodStressPeak> peaks;
  std::vector<VesselPlace> places;
  const auto add = [&](double r, double z, double ahead_deg, double stress, int times) {
    for (int k = 0; k < times; ++k) {
      RodStressPeak p{};
      p.stress_Pa = stress;
      peaks.push_back(p);
      places.push_back({r, z, ahead_deg * M_PI / 180});
    }
  };
  add(0.99 * R, 0.5 * d, 3, 10, 60);   // outer column, base row, first angle bin: high
  add(0.99 * R, 0.5 * d, 3, 1, 40);    // same bin: low
  add(0.01 * R, 4.5 * d, 80, 10, 10);  // inner column, fifth row: too few to show
  const RodStressMap v = vessel_stress_map(peaks, places, 5, g, d);
  ASSERT_EQ(v.nx(), 12u);
  ASSERT_EQ(v.ny(), 5u);  // up to the highest centre, in diameters
  EXPECT_EQ(v.all[11], 100);
  EXPECT_EQ(v.high[11], 60);
  EXPECT_EQ(v.all[4 * 12], 10);
  const std::vector<double> f = v.high_fraction();
  EXPECT_DOUBLE_EQ(f[11], 0.6);
  EXPECT_TRUE(std::isnan(f[4 * 12]));
  EXPECT_TRUE(std::isnan(f[0]));
  const RodStressMap b = base_stress_map(peaks, places, 5, g, d);
  ASSERT_EQ(b.nx(), 12u);              // 12 angle bins of 7.5 deg
  EXPECT_EQ(b.all[11 * 12 + 0], 100);  // row: the outer r bin; column: the first angle bin
  std::int64_t all = 0;
  for (std::int64_t n : b.all) all += n;
  EXPECT_EQ(all, 100);  // the rods above one diameter are not in the base layer
}

}  // namespace
}  // namespace mixstress::testing
