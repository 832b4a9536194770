// The scenes at the extremes a user can ask for (issue 25, part 4), run as
// the user runs them: each either works within a measured bound or is
// refused, naming the value and the limit, with a non-zero exit and no run
// file left. Impeller speed from 5 to 1000 rpm (and a Hertz scene whose
// blade tip outruns the contact-time estimate), a single particle, an
// overfilled vessel; the rod mixer's single rod and overfilled vessel, and
// a signal while it settles.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "host/errors.hpp"
#include "host/hdf5_file.hpp"
#include "run_binary.hpp"
#include "scratch_dir.hpp"

namespace mixstress::testing {
namespace {

namespace fs = std::filesystem;

// About 2,000 spheres of 4 mm (test_refusals' small bed), a coarse step,
// the spin-up and measured window set per case.
std::string small_bed(double spinup_rev, double measured_rev, const std::string& extra = "") {
  return extra + "[bed]\nmass_kg = 0.087\nmedian_diameter_mm = 4\n[time]\ndt_s = 0\ndt_over_tc = 0.1\nmax_spinup_revolutions = " +
         std::to_string(spinup_rev) + "\nrevolutions = " + std::to_string(measured_rev) +
         "\n[settle]\nke_per_particle_J = 1e-7\nmax_time_s = 0.3\n[output]\nsnapshot_interval_rev = 0.01\nsample_interval_s = 5e-5\n";
}

struct Extremes : ::testing::Test {
  fs::path dir = scratch_dir("extremes");
  Outcome bed(const std::string& scene, const std::string& args) {
    std::ofstream(dir / "scene.toml", std::ios::trunc) << scene;
    return run(MIXSTRESS_AGITATED_BED, "--scene scene.toml --no-pictures --settled-dir settled --threads 1 " + args, dir);
  }
  static double scalar(const fs::path& file, const std::string& name) { return h5::File::open(file.string()).read_scalar<double>(name); }
  static std::int64_t count(const fs::path& file, const std::string& name) {
    return h5::File::open(file.string()).read_scalar<std::int64_t>(name);
  }
};

// 5 to 1000 rpm at the same step (the overlap guard off): nothing leaves
// the vessel, and the largest overlap stays well below the radius. It is
// the pinch between the blade tip and the wall (a gap of 4.23 mm for
// spheres up to 4.84 mm), set by where particles happen to be, not by the
// impact speed: measured 0.124 of the smallest radius at 5 and 78 rpm,
// 0.143 at 300-1000 rpm, 0.162 at 1500 (Clang build), 0.245 at 1000 rpm on
// GCC's portable kernels, whose bed differs in its bits. (2000 rpm throws
// particles out of the domain: test_refusals'
// ParticleLeavingStopsAfterTheRunFile.)
TEST_F(Extremes, ImpellerFrom5To1000RpmKeepsEveryParticleAndBoundsTheOverlap) {
  for (const auto& [rpm, spinup, measured] : {std::tuple{"5", 0.007, 0.001}, std::tuple{"1000", 0.03, 0.1}}) {
    const Outcome o =
        bed(small_bed(spinup, measured), std::string("--rpm ") + rpm + " --overlap-error 2 --overlap-warning 1 --output r" + rpm + ".h5");
    ASSERT_EQ(o.rc, 0) << rpm << " rpm: " << o.err;
    const fs::path f = dir / (std::string("r") + rpm + ".h5");
    EXPECT_EQ(count(f, "results/particles_lost"), 0) << rpm;
    const double overlap = scalar(f, "results/largest_overlap_over_smallest_radius");
    EXPECT_GT(overlap, 0) << rpm << " rpm";
    EXPECT_LT(overlap, 0.5) << rpm << " rpm";
    EXPECT_TRUE(std::isfinite(scalar(f, "results/mean_impeller_torque_z_Nm"))) << rpm;
    // The phases' wall times (fill and settle, spin-up, measurement) and the
    // page beside the run file, written without pictures too.
    std::vector<double> wall(3);
    h5::File::open(f.string()).read("results/phase_wall_s", wall.data(), 3);
    for (double w : wall) EXPECT_GT(w, 0) << rpm;
    EXPECT_LT(wall[0] + wall[1] + wall[2], 1.01 * scalar(f, "provenance/wall_time_s")) << rpm;
    EXPECT_GT(scalar(f, "results/end_time_s"), scalar(f, "results/measure_start_time_s")) << rpm;
    const std::string page = slurp(dir / (std::string("r") + rpm + "_report.html"));
    EXPECT_TRUE(contains(page, "The answer: attrition per revolution")) << rpm;
    EXPECT_TRUE(contains(page, "No pictures were found")) << rpm;
    // The W table holds the run file's numbers (4 significant digits), the headline system's first.
    const double w4 = scalar(f, "measurement/04/W_I1_percent");
    EXPECT_TRUE(contains(page, fmt::format("W(I=1) = {:.4g} % of the bed mass per revolution at theta_sec = 25 deg, n_d = 3", w4))) << rpm;
    EXPECT_TRUE(contains(page, fmt::format("<td>theta_sec = 40 deg, n_d = 4</td><td>{:.4g}</td><td>{:.4g}</td>",
                                           scalar(f, "measurement/08/Np_ave"), scalar(f, "measurement/08/W_I1_percent"))))
        << rpm;
  }
}

// Hertz's contact time falls as the impact speed's -1/5 power: a blade tip
// faster than contact.impact_velocity_m_s is named with the step's fraction
// of a tip impact (1000 rpm at 0.1 t_c: 0.134), and refused past the limit
// (2000 rpm at 0.15 t_c: 0.232 > 0.2), with no run file.
TEST_F(Extremes, HertzTipFasterThanTheImpactSpeedIsNamedOrRefused) {
  const std::string hertz = "[contact]\nmodel = \"hertz-mindlin\"\n";
  const Outcome w = bed(small_bed(0.03, 0.1, hertz), "--rpm 1000 --output h1000.h5");
  ASSERT_EQ(w.rc, 0) << w.err;
  EXPECT_TRUE(contains(w.err, "the blade tip moves at 4.4 m/s (impeller.rpm = 1000), faster than contact.impact_velocity_m_s = 1 m/s"))
      << w.err;
  EXPECT_TRUE(contains(w.err, "is 0.134 of it")) << w.err;
  EXPECT_EQ(count(dir / "h1000.h5", "results/particles_lost"), 0);
  std::string fast = small_bed(0.03, 0.1, hertz);
  fast.replace(fast.find("dt_over_tc = 0.1"), 16, "dt_over_tc = 0.15");
  const Outcome r = bed(fast, "--rpm 2000 --sample-steps 50 --output h2000.h5");
  EXPECT_EQ(r.rc, kExitInput) << r.err;
  EXPECT_TRUE(contains(r.err, "is 0.232 of it, above the stability limit 0.2")) << r.err;
  EXPECT_TRUE(contains(r.err, "impeller.rpm = 2000")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "h2000.h5"));
}

// One sphere (0.1 g of 6 mm spheres): the run goes to its end, says the
// measurement cells held nothing, and its numbers are zero, not NaN.
TEST_F(Extremes, SingleParticleRunsToTheEnd) {
  const Outcome o = bed(small_bed(0.03, 0.02), "--bed-mass-kg 1e-4 --d-med-mm 6 --output one.h5");
  ASSERT_EQ(o.rc, 0) << o.err;
  const fs::path f = dir / "one.h5";
  EXPECT_EQ(count(f, "results/particle_count"), 1);
  EXPECT_EQ(count(f, "results/particles_lost"), 0);
  EXPECT_TRUE(contains(o.err, "held no particle in any cell")) << o.err;
  EXPECT_TRUE(contains(o.out, "particles: 1 ")) << o.out;
  EXPECT_EQ(scalar(f, "results/mean_impeller_torque_z_Nm"), scalar(f, "results/mean_impeller_torque_z_Nm"));  // not NaN
  EXPECT_LT(std::abs(scalar(f, "results/mean_impeller_torque_z_Nm")), 1e-4);
}

// An overfilled vessel: 50 kg of the reference 3 mm spheres would start as
// a loose fill 45 m high; refused before any work, naming the mass, the
// height and the settling cap.
TEST_F(Extremes, OverfilledVesselIsRefused) {
  const Outcome o = run(MIXSTRESS_AGITATED_BED, "--bed-mass-kg 50 --no-pictures --output big.h5", dir);
  EXPECT_EQ(o.rc, kExitInput) << o.err;
  EXPECT_TRUE(contains(o.err, "bed.mass_kg = 50 kg of 3 mm particles: the loose fill reaches 45.5 m")) << o.err;
  EXPECT_TRUE(contains(o.err, "too long for settle.max_time_s = 0.6 s")) << o.err;
  EXPECT_EQ(files_left(dir), 0);
}

// The rod mixer: one rod lies on the base and is pushed by the blades to
// the end of the run; an overfilled vessel (50 kg of rods: a loose fill
// 32 m high) and a fill of more rods than the program takes are refused
// by --fill-kg, with no run file.
TEST_F(Extremes, RodMixerSingleRodAndOverfilledVessel) {
  const Outcome one = run(MIXSTRESS_ROD_MIXER,
                          "--fill-kg 8.5e-5 --measured-rev 0.05 --max-spinup-rev 0.5 --threads 1 --no-pictures --output one.h5 "
                          "--settled one_settled.h5",
                          dir);
  ASSERT_EQ(one.rc, 0) << one.err;
  EXPECT_TRUE(contains(one.out, "rod_mixer: 1 rod of AR 3")) << one.out;
  const h5::File f = h5::File::open((dir / "one.h5").string());
  EXPECT_EQ(f.read_scalar<std::int64_t>("/rods"), 1);
  // Lying on the base between two supports, its bending moment at the
  // centre-plane is about rho pi r^2 g (a^2/2 - r^2/4) = 3.9e-7 N m; the
  // blades push it, so its largest stress is of that order.
  const double largest_Pa = f.read_scalar<double>("/summary/max_stress_Pa");
  EXPECT_GT(largest_Pa, 50);
  EXPECT_LT(largest_Pa, 5000);
  for (const auto& [args, says] : {std::pair{"--fill-kg 50", "--fill-kg 50 kg: the loose fill of 589463 rods reaches 32.4 m"},
                                   {"--fill-kg 50 --diameter-mm 0.5 --settle-max-s 100",
                                    "--fill-kg 50 kg makes 127323954 rods, more than the 2e+06 this program takes"}}) {
    const Outcome o = run(MIXSTRESS_ROD_MIXER, std::string(args) + " --threads 1 --no-pictures --output big.h5", dir);
    EXPECT_EQ(o.rc, kExitInput) << args << ": " << o.err;
    EXPECT_TRUE(contains(o.err, says)) << o.err;
    EXPECT_FALSE(fs::exists(dir / "big.h5"));
  }
}

// A signal while the rod mixer settles a large fill (23,600 rods) stops it
// at the next poll (every 2,000 steps) with the interrupted exit code and
// nothing saved; before, the settling ignored it (a 50 kg fill ran on for
// two hours after SIGTERM).
TEST_F(Extremes, RodMixerSettlingStopsOnASignal) {
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome o = run(MIXSTRESS_ROD_MIXER, "--fill-kg 2 --threads 1 --no-pictures --output big.h5 --settled big_settled.h5", dir,
                        "timeout --preserve-status -s TERM 3 ");
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(o.rc, kExitInterrupted) << o.err;
  EXPECT_TRUE(contains(o.err, "interrupted while settling")) << o.err;
  EXPECT_LT(wall_s, 120);
  EXPECT_FALSE(fs::exists(dir / "big.h5"));
  EXPECT_FALSE(fs::exists(dir / "big_settled.h5"));
}

}  // namespace
}  // namespace mixstress::testing
