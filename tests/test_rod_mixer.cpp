// The rod mixer (host/rod_mixer.hpp, scenarios/rod_mixer.cpp): the
// reference fill is the rods of the fill mass, inside the vessel, clear of
// the shaft and above the blades with no overlaps; where a rod is relative
// to the blades; the fractions of where the high stresses are; and a small
// run of the binary end to end (its run file holds the rod-samples, the
// profile and the torque; the settled bed is cached and reused), with bad
// flags refused by name before any work; the pictures drawn; the run's
// headline numbers and maps; the scene file and the parametric study (an
// interrupted case resumed, finished ones read back).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "host/file_lock.hpp"
#include "host/hdf5_file.hpp"
#include "host/rod_mixer.hpp"
#include "run_binary.hpp"
#include "scratch_dir.hpp"
#include "xdmf_check.hpp"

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

std::vector<double> peaks_of(const std::filesystem::path& p) {
  const h5::File f = h5::File::open(p.string());
  std::vector<double> v(f.rows("/rod_stress/peaks") * 15);
  f.read("/rod_stress/peaks", v.data(), v.size() / 15, 15);
  return v;
}

// The headline numbers agree with the rod-samples (stored in single
// precision), and the maps hold every rod-sample (the vessel) and those of
// the base layer.
void expect_summary_and_maps(const h5::File& f, const std::vector<double>& rows, std::size_t n) {
  double largest = 0;
  std::int64_t base = 0;
  for (std::size_t k = 0; k < n; ++k) largest = std::max(largest, rows[k * 15 + 2]), base += rows[k * 15 + 9] < 3e-3;
  EXPECT_NEAR(f.read_scalar<double>("/summary/max_stress_Pa"), largest, 1e-6 * largest);
  EXPECT_EQ(f.read_scalar<std::int64_t>("/summary/rod_samples"), std::int64_t(n));
  const double share = f.read_scalar<double>("/summary/sampling_share");
  EXPECT_TRUE(share > -0.05 && share < 0.5) << share;  // a difference of wall times: noise can make it slightly negative
  EXPECT_GT(f.read_scalar<double>("/summary/wall_s_per_revolution"), 0);
  EXPECT_NEAR(f.read_scalar<double>("/summary/settled_top_m"), 8.8e-3, 3e-3);
  const auto total = [&](const std::string& name) {
    const std::size_t rows_n = f.rows(name);
    std::vector<std::int64_t> v(rows_n * (f.rows(name.substr(0, name.rfind('/')) + "/x_edges") - 1));
    f.read(name, v.data(), v.size());
    return std::accumulate(v.begin(), v.end(), std::int64_t(0));
  };
  EXPECT_EQ(total("/rod_stress/vessel_map/all"), std::int64_t(n));
  EXPECT_EQ(total("/rod_stress/base_map/all"), base);
  const std::int64_t high = total("/rod_stress/vessel_map/high");
  EXPECT_NEAR(double(high), 0.1 * double(n), 0.02 * double(n));  // above the 0.9 quantile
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
  for (const char* png : {"a_rods.png", "a_rods_top.png", "a_loads.png", "a_weibull.png", "a_vessel_map.png", "a_base_map.png"})
    EXPECT_GT(std::filesystem::file_size(dir / "a_pictures" / png), 10000u) << png;
  EXPECT_TRUE(contains(a.out, "settled bed saved to rod_mixer_settled.h5")) << a.out;
  EXPECT_TRUE(contains(a.out, "Weibull fit")) << a.out;
  // The run's page beside it: the headline, the tables, the six pictures linked into a_pictures/.
  const std::string page = slurp(dir / "a_report.html");
  EXPECT_TRUE(contains(page, "largest stress per rod-sample: 99th percentile")) << page;
  EXPECT_TRUE(contains(page, "Weibull fit of the tail")) << page;
  for (const char* png : {"a_rods.png", "a_weibull.png", "a_base_map.png"})
    EXPECT_TRUE(contains(page, std::string("<img src=\"a_pictures/") + png + "\"")) << png;
  const Outcome b = run(MIXSTRESS_ROD_MIXER, args + " --output b.h5 --no-pictures", dir);
  ASSERT_EQ(b.rc, 0) << b.out << b.err;
  EXPECT_TRUE(contains(b.out, "settled bed loaded from rod_mixer_settled.h5")) << b.out;
  EXPECT_TRUE(contains(slurp(dir / "b_report.html"), "No pictures were drawn"));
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
  // The sidecar: every DataItem names a dataset of a.h5 of its shape and
  // type, the rods' rows (tests/xdmf_check.hpp).
  const XdmfReport xmf = check_xdmf_file(dir / "a.xmf");
  EXPECT_TRUE(xmf.ok()) << xmf.text();
  EXPECT_EQ(xmf.data_items, 6);
  EXPECT_TRUE(contains(slurp(dir / "a.xmf"), fmt::format("NumberOfElements=\"{}\"", rods)));
  std::vector<double> prof(21 * 5);
  fa.read("/rod_stress/profile", prof.data(), 21, 5);
  EXPECT_NEAR(prof[10 * 5], 0, 1e-15);
  expect_summary_and_maps(fa, pa, n);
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
  // Stopped inside the spin-up's half revolution, resumed: the same bits.
  const Outcome e = run(MIXSTRESS_ROD_MIXER, args + " --output e.h5 --no-pictures --stop-after-spinup-steps 5000", dir);
  ASSERT_EQ(e.rc, 130) << e.out << e.err;
  const Outcome e2 = run(MIXSTRESS_ROD_MIXER, args + " --output e.h5 --no-pictures --resume e.checkpoint.h5", dir);
  ASSERT_EQ(e2.rc, 0) << e2.out << e2.err;
  EXPECT_TRUE(contains(e2.out, "resumed from e.checkpoint.h5 at t = ")) << e2.out;
  EXPECT_EQ(peaks_of(dir / "e.h5"), pa);
  const std::size_t at = a.out.find("spin-up: ");  // the half revolution's torque, summed across the stop
  ASSERT_NE(at, std::string::npos) << a.out;
  EXPECT_TRUE(contains(e2.out, a.out.substr(at, a.out.find('\n', at) - at))) << a.out << e2.out;
}

constexpr const char* kTinyScene =
    "fill-kg = 0.005\nrpm = 120\nsettle-max-s = 0.12\nke-per-rod-J = 1e-7\nmax-spinup-rev = 0.5\nmeasured-rev = 0.05\nsample-ms = 1.5\n";

// The finished two-case study in dir/s (its table `table`), shared out
// with --study-cases; and the refusals around it.
void expect_study_shared_out(const std::filesystem::path& dir, const std::string& table) {
  // A study shared out (--study-cases): a case not chosen and not finished
  // is left out of the table; the chosen one runs and gives the same row
  // (but for its wall time, the last two columns).
  const auto without_wall = [](const std::string& t) {
    std::string o, line;
    for (std::istringstream in(t); std::getline(in, line);) {
      for (int k = 0; k < 3 && !line.empty(); ++k) line.erase(line.rfind('|'));
      o += line + "\n";
    }
    return o;
  };
  std::filesystem::remove(dir / "s" / "rpm_160.summary.h5");
  const Outcome ref_only = run(MIXSTRESS_ROD_MIXER, "--study study.toml --study-dir s --study-cases reference", dir);
  ASSERT_EQ(ref_only.rc, 0) << ref_only.out << ref_only.err;
  EXPECT_TRUE(contains(ref_only.out, "case 2/2 rpm_160: not finished and not in --study-cases: left out")) << ref_only.out;
  for (const char* folder : {"reference_pictures", "rpm_160_pictures"})  // (no case ran: no pictures folder made)
    EXPECT_FALSE(std::filesystem::exists(dir / "s" / folder)) << folder;
  EXPECT_TRUE(std::filesystem::exists(dir / "s" / "study_rpm_stress.png"));
  const std::string ref_page = slurp(dir / "s" / "study.md");
  const std::string ref_table = ref_page.substr(0, ref_page.find("\n\n") + 1);
  EXPECT_EQ(std::count(ref_table.begin(), ref_table.end(), '\n'), 3) << ref_page;
  EXPECT_EQ(ref_table, table.substr(0, ref_table.size()));
  EXPECT_TRUE(contains(ref_page, "\nNot in this table (not finished, not in --study-cases): rpm_160.\n")) << ref_page;
  const Outcome chosen = run(MIXSTRESS_ROD_MIXER, "--study study.toml --study-dir s --no-pictures --study-cases rpm_160", dir);
  ASSERT_EQ(chosen.rc, 0) << chosen.out << chosen.err;
  EXPECT_TRUE(contains(chosen.out, "case 2/2 rpm_160: running")) << chosen.out;
  EXPECT_EQ(without_wall(slurp(dir / "s" / "study.md")), without_wall(table));
  const Outcome unknown = run(MIXSTRESS_ROD_MIXER, "--study study.toml --study-dir s --study-cases rpm_7", dir);
  EXPECT_NE(unknown.rc, 0);
  EXPECT_TRUE(contains(unknown.err, "--study-cases: 'rpm_7' is no case of study.toml (its cases: reference, rpm_160)")) << unknown.err;
  const Outcome alone = run(MIXSTRESS_ROD_MIXER, "--scene scene.toml --study-cases reference --output alone.h5", dir);
  EXPECT_NE(alone.rc, 0);
  EXPECT_TRUE(contains(alone.err, "--study-cases without --study FILE")) << alone.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "alone.h5"));
  // A table file there that is not the study's is not replaced.
  std::ofstream(dir / "s" / "study.md", std::ios::trunc) << "my own notes\n";
  const Outcome notes = run(MIXSTRESS_ROD_MIXER, "--study study.toml --study-dir s --no-pictures", dir);
  EXPECT_NE(notes.rc, 0);
  EXPECT_TRUE(contains(notes.err, "study.md")) << notes.err;
  EXPECT_EQ(slurp(dir / "s" / "study.md"), "my own notes\n");
}

// Positions, orientations and angular momenta of a state file's rods.
std::vector<double> rod_state_of(const std::filesystem::path& p) {
  const h5::File f = h5::File::open(p.string());
  std::vector<double> all;
  for (const char* name : {"particles/position", "particles/orientation", "particles/angular_momentum"}) {
    const std::size_t rows = f.rows(name);
    std::vector<double> v(rows * (std::string(name) == "particles/orientation" ? 4 : 3));
    f.read(name, v.data(), v.size());
    all.insert(all.end(), v.begin(), v.end());
  }
  return all;
}

// A settling stopped part way (exit 130, its checkpoint beside the cache)
// goes on when the same command runs again, on another thread count, to
// the bed of a settling never stopped, to the bit; the checkpoint is
// removed once the bed is settled.
TEST(RodMixer, StoppedSettlingGoesOnToTheSameBed) {
  const auto dir = scratch_dir("rod_mixer_settling");
  const std::string args = "--fill-kg 0.005 --rpm 120 --settle-max-s 0.12 --ke-per-rod-J 1e-7 --no-pictures --bench-steps 10 --output x.h5";
  const Outcome whole = run(MIXSTRESS_ROD_MIXER, args + " --threads 2 --settled whole_settled.h5", dir);
  ASSERT_EQ(whole.rc, 0) << whole.out << whole.err;
  const Outcome cut = run(MIXSTRESS_ROD_MIXER, args + " --threads 1 --settled cut_settled.h5 --stop-after-settle-steps 20000", dir);
  ASSERT_EQ(cut.rc, 130) << cut.out << cut.err;
  EXPECT_TRUE(contains(cut.err, "interrupted while settling (t = 0.0147 s): checkpoint written to cut_settled.settling.h5")) << cut.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "cut_settled.h5"));
  ASSERT_TRUE(std::filesystem::exists(dir / "cut_settled.settling.h5"));
  const Outcome rest = run(MIXSTRESS_ROD_MIXER, args + " --threads 2 --settled cut_settled.h5", dir);
  ASSERT_EQ(rest.rc, 0) << rest.out << rest.err;
  EXPECT_TRUE(contains(rest.out, "settling resumed from cut_settled.settling.h5 (t = 0.0147 s)")) << rest.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "cut_settled.settling.h5"));
  const std::vector<double> a = rod_state_of(dir / "whole_settled.h5"), b = rod_state_of(dir / "cut_settled.h5");
  EXPECT_EQ(a.size(), 59u * 10);
  EXPECT_EQ(a, b);
}

// A study of two cases: its reference case, interrupted beforehand, is
// resumed and gives the bits of a single run of the same scene (given as a
// scene file); the rpm case reuses the reference's settled bed; run again,
// both are read back and the table is the same.
TEST(RodMixer, StudyResumesACaseAndReadsFinishedOnesBack) {
  const auto dir = scratch_dir("rod_mixer_study");
  std::ofstream(dir / "scene.toml") << kTinyScene;
  std::ofstream(dir / "study.toml") << "[reference]\n" << kTinyScene << "[factors]\nrpm = [120, 160]\n";
  std::filesystem::create_directories(dir / "s");
  const Outcome cut =
      run(MIXSTRESS_ROD_MIXER,
          "--scene scene.toml --output s/reference.h5 --settled s/reference_settled.h5 --no-pictures --stop-after-samples 4", dir);
  ASSERT_EQ(cut.rc, 130) << cut.out << cut.err;
  const Outcome st = run(MIXSTRESS_ROD_MIXER, "--study study.toml --study-dir s --no-pictures", dir);
  ASSERT_EQ(st.rc, 0) << st.out << st.err;
  EXPECT_TRUE(contains(st.out, "case 1/2 reference: resuming")) << st.out;
  EXPECT_TRUE(contains(st.out, "case 2/2 rpm_160: running")) << st.out;
  EXPECT_TRUE(contains(st.out, "settled bed loaded from s/reference_settled.h5")) << st.out;
  const std::string table = slurp(dir / "s" / "study.md");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 4) << table;
  const Outcome one = run(MIXSTRESS_ROD_MIXER, "--scene scene.toml --output one.h5 --settled s/reference_settled.h5 --no-pictures", dir);
  ASSERT_EQ(one.rc, 0) << one.out << one.err;
  EXPECT_EQ(peaks_of(dir / "one.h5"), peaks_of(dir / "s" / "reference.h5"));
  EXPECT_NE(peaks_of(dir / "s" / "rpm_160.h5"), peaks_of(dir / "s" / "reference.h5"));
  const Outcome again = run(MIXSTRESS_ROD_MIXER, "--study study.toml --study-dir s --no-pictures", dir);
  ASSERT_EQ(again.rc, 0) << again.out << again.err;
  EXPECT_TRUE(contains(again.out, "case 1/2 reference: finished, read back")) << again.out;
  EXPECT_TRUE(contains(again.out, "case 2/2 rpm_160: finished, read back")) << again.out;
  EXPECT_EQ(slurp(dir / "s" / "study.md"), table);
  // Only the cases' summary files kept (a study carried to another machine):
  // read back from them, the same table; a summary file that is not one is
  // refused before any case runs.
  for (const char* f : {"reference.h5", "rpm_160.h5"}) std::filesystem::remove(dir / "s" / f);
  const Outcome kept = run(MIXSTRESS_ROD_MIXER, "--study study.toml --study-dir s --no-pictures", dir);
  ASSERT_EQ(kept.rc, 0) << kept.out << kept.err;
  EXPECT_TRUE(contains(kept.out, "case 1/2 reference: finished, read back from s/reference.summary.h5")) << kept.out;
  EXPECT_TRUE(contains(kept.out, "case 2/2 rpm_160: finished, read back from s/rpm_160.summary.h5")) << kept.out;
  EXPECT_EQ(slurp(dir / "s" / "study.md"), table);
  std::filesystem::remove(dir / "s" / "rpm_160.summary.h5");
  std::ofstream(dir / "s" / "rpm_160.summary.h5") << "not ours\n";
  const Outcome foreign = run(MIXSTRESS_ROD_MIXER, "--study study.toml --study-dir s --no-pictures", dir);
  EXPECT_NE(foreign.rc, 0);
  EXPECT_TRUE(contains(foreign.err, "s/rpm_160.summary.h5 exists and is not a case summary of rod_mixer")) << foreign.err;
  EXPECT_FALSE(contains(foreign.out, "case 1/2")) << foreign.out;
  expect_study_shared_out(dir, table);
}

// Scene and study files: a key that is no flag, a value out of range, a
// flag the study sets itself, a flag beside --study: refused by name, and
// no file made.
TEST(RodMixer, BadSceneAndStudyFilesAreRefusedByName) {
  const auto dir = scratch_dir("rod_mixer_bad_files");
  for (const auto& [file, text, args, needle] : std::vector<std::array<std::string, 4>>{
           {"a.toml", "bogus = 1\n", "--scene a.toml", "unknown key 'bogus'"},
           {"b.toml", "fill-kg = -1\n", "--scene b.toml", "--fill-kg: -1 kg is out of range"},
           {"c.toml", "[reference]\nbogus = 1\n[factors]\nrpm = [60]\n", "--study c.toml", "unknown key 'bogus'"},
           {"d.toml", "[reference]\noutput = \"x.h5\"\n[factors]\nrpm = [60]\n", "--study d.toml", "output is set by the study"},
           {"e.toml", "[factors]\nrpm = [-1]\n", "--study e.toml", "--rpm: -1 rev/min is out of range"},
           {"f.toml", "[factors]\nrpm = 60\n", "--study f.toml", "rpm must be a non-empty array"},
           {"g.toml", "[factors]\nrpm = [60]\n", "--study g.toml --fill-kg 0.1", "--fill-kg with --study"},
           {"h.toml", "rpm = 60\n", "--study h.toml --scene h.toml", "--scene with --study"},
           {"i.toml", "overwrite = true\n", "--scene i.toml", "overwrite: This option is not allowed in a configuration file"}}) {
    std::ofstream(dir / file) << text;
    const Outcome o = run(MIXSTRESS_ROD_MIXER, args, dir);
    EXPECT_NE(o.rc, 0) << args;
    EXPECT_TRUE(contains(o.out + o.err, needle)) << args << ": " << o.out << o.err;
    std::filesystem::remove(dir / file);
    EXPECT_EQ(files_left(dir), 0) << args;
  }
  // Exit codes: a bad scene or input file is an input error (3), the same
  // value on the command line a usage error (2); a --resume file that is not
  // this run's checkpoint is refused before the bed is settled.
  std::ofstream(dir / "b.toml") << "fill-kg = -1\n";
  std::ofstream(dir / "junk.h5") << "not a checkpoint\n";
  std::ofstream(dir / "syntax.toml") << "rpm = 60\n[a\n";
  std::ofstream(dir / "section.toml") << "[mixer]\nrpm = 60\n";
  std::ofstream(dir / "help.toml") << "help = true\n";
  std::ofstream(dir / "sections.toml") << "sections = 4\n";
  std::ofstream(dir / "twice.toml") << "[factors]\nrpm = [60, 60]\n";
  std::ofstream(dir / "negative.toml") << "[factors]\nrpm = [60, -5]\n";
  for (const auto& [args, rc, needle] : std::vector<std::tuple<std::string, int, std::string>>{
           {"--scene b.toml", 3, "b.toml: --fill-kg: -1 kg is out of range (0, 100] kg (the scene file's key fill-kg)"},
           {"--scene b.toml --fill-kg -2", 2, "--fill-kg: -2 kg is out of range"},
           {"--scene missing.toml", 3, "--scene: no such file: missing.toml"},
           {"--study missing.toml", 3, "--study: no such file: missing.toml"},
           {"--fill-kg 0.005 --resume missing.h5", 3, "--resume missing.h5: no such file"},
           {"--fill-kg 0.005 --resume junk.h5", 3, "--resume: not an HDF5 file"},
           {"--scene syntax.toml", 3, "syntax.toml: TOML syntax error at line 2"},
           {"--scene section.toml", 3, "section.toml: [mixer]: no sections here"},
           {"--scene help.toml", 3, "help.toml: help: This option is not allowed in a configuration file"},
           {"--scene b.toml --scene b.toml", 2, "--scene: At Most 1 required but received 2"},
           {"--fill-kg 0.005 --sections 4", 2, "sections = 4: must be odd"},
           {"--scene sections.toml", 3, "sections = 4: must be odd"},
           {"--study twice.toml", 3, "--study twice.toml: factors.rpm holds 60 twice"},
           {"--study negative.toml", 3, "--study negative.toml: case rpm_-5: --rpm: -5 rev/min is out of range"}}) {
    const Outcome o = run(MIXSTRESS_ROD_MIXER, args + " --no-pictures", dir);
    EXPECT_EQ(o.rc, rc) << args << ": " << o.err;
    EXPECT_TRUE(contains(o.err, needle)) << args << ": " << o.out << o.err;
    EXPECT_FALSE(contains(o.out, "settled")) << args << ": " << o.out;
    EXPECT_EQ(files_left(dir), 8) << args;
  }
  // A refused run leaves no pictures folder either (it is made when the pictures are drawn).
  const Outcome pictures = run(MIXSTRESS_ROD_MIXER, "--fill-kg 0.005 --output p.h5 --resume junk.h5", dir);
  EXPECT_EQ(pictures.rc, 3) << pictures.err;
  EXPECT_EQ(files_left(dir), 8);
}

TEST(RodMixer, BadFlagsAreRefusedByName) {
  const auto dir = scratch_dir("rod_mixer_bad");
  for (const auto& [args, needle] : std::vector<std::pair<std::string, std::string>>{
           {"--aspect-ratio 0.5", "--aspect-ratio"},
           {"--fill-kg nan", "--fill-kg"},
           {"--rpm -3", "--rpm"},
           {"--sections 20", "sections = 20"},
           {"--aspect-ratio 14", "do not fit"},
           {"--fill-kg 1e-9", "less than one rod"},
           {"--bogus 1", "--bogus"},
           {"--sample-ms 100 --measured-rev 0.05 --rpm 120", "--sample-ms 100 ms leaves fewer than 10 samples"},
           {"--output ./x.h5 --settled x.h5", "--output and --settled name the same file"},
           {"--output x.h5 --settled x.checkpoint.h5", "--settled and --output (its checkpoint) name the same file"}}) {
    const Outcome o = run(MIXSTRESS_ROD_MIXER, args, dir);
    EXPECT_NE(o.rc, 0) << args;
    EXPECT_TRUE(contains(o.out + o.err, needle)) << args << ": " << o.out << o.err;
    EXPECT_EQ(files_left(dir), 0) << args;
  }
  // A bad OMP_NUM_THREADS (the OpenMP runtime asserts on "-3") is refused by name.
  const Outcome omp = run(std::string("env OMP_NUM_THREADS=-3 ") + MIXSTRESS_ROD_MIXER, "--fill-kg 0.005", dir);
  EXPECT_EQ(omp.rc, 2) << omp.err;
  EXPECT_TRUE(contains(omp.err, "OMP_NUM_THREADS = '-3' is not a thread count")) << omp.err;
  EXPECT_EQ(files_left(dir), 0);
  // Someone's file where the checkpoint of --output would go is refused with
  // --resume too (the run would replace it, and remove it at its end).
  std::ofstream(dir / "b.checkpoint.h5") << "notes\n";
  std::ofstream(dir / "other.h5") << "not a checkpoint\n";
  const Outcome in_way = run(MIXSTRESS_ROD_MIXER, "--output b.h5 --resume other.h5", dir);
  EXPECT_EQ(in_way.rc, 2) << in_way.err;
  EXPECT_TRUE(contains(in_way.err, "b.checkpoint.h5 exists and is not a checkpoint of this run")) << in_way.err;
  EXPECT_EQ(slurp(dir / "b.checkpoint.h5"), "notes\n");
  // A run on an output that another run is writing (it holds the claim) is
  // refused before any work: two runs on one output would share one checkpoint.
  {
    const RunOutputLock other("--output", (dir / "held.h5").string());
    const Outcome held = run(MIXSTRESS_ROD_MIXER, "--fill-kg 0.005 --output held.h5 --no-pictures", dir);
    EXPECT_EQ(held.rc, kExitIo) << held.err;
    EXPECT_TRUE(contains(held.err, "--output held.h5: another run is writing it now")) << held.err;
    EXPECT_FALSE(contains(held.out, "settled")) << held.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "held.h5.lock"));
}

}  // namespace
}  // namespace mixstress::testing
