// The trade study (agitated_bed --study, host/bed_study.hpp) on a small bed:
// a variant that changes nothing the bed does (a guard) starts from the
// reference's steady state and reproduces its answers to the bit (the
// common state is exact); one that measures otherwise starts there too; one
// that changes the physics spins up on its own. A second invocation reads
// every run back; two ranks (Open MPI's environment) share the variants and
// give the same table; bad study files are refused naming the variant and
// the key, before any work.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <tuple>

#include "host/bed_study.hpp"
#include "host/bed_study_table.hpp"
#include "host/run_file_reader.hpp"
#include "run_binary.hpp"
#include "scratch_dir.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

namespace fs = std::filesystem;

constexpr const char* kScene =
    "[bed]\nmass_kg = 0.087\nmedian_diameter_mm = 4\n[time]\ndt_s = 0\ndt_over_tc = 0.1\nmax_spinup_revolutions = 0.03\n"
    "[settle]\nke_per_particle_J = 1e-7\nmax_time_s = 0.3\n[output]\nsnapshot_interval_rev = 0.01\nsample_interval_s = 5e-5\n";
constexpr const char* kStudy =
    "[study]\nrevolutions = 0.02\n"
    "[[variant]]\nname = \"same_physics\"\nguard.overlap_warning = 0.06\n"
    "[[variant]]\nname = \"interval_15\"\nmeasurement.interval_deg = 15\n"
    "[[variant]]\nname = \"rpm_100\"\nimpeller.rpm = 100\n"
    "[[variant]]\nname = \"near_shell_0.3\"\nlists.near_shell_fraction = 0.3\n";

struct BedStudy : ::testing::Test {
  fs::path dir = scratch_dir("bed_study");
  void SetUp() override {
    std::ofstream(dir / "scene.toml") << kScene;
    std::ofstream(dir / "study.toml") << kStudy;
  }
  Outcome study(const fs::path& cwd, const std::string& runs, const std::string& prefix = "") {
    fs::create_directories(cwd);
    return run(MIXSTRESS_AGITATED_BED,
               fmt::format("--scene {} --study {} --study-dir {} --settled-dir {} --threads 1", (dir / "scene.toml").string(),
                           (dir / "study.toml").string(), (dir / runs).string(), (dir / "settled").string()),
               cwd, prefix);
  }
  std::vector<SystemResult> systems(const std::string& runs, const std::string& name) {
    return RunFileReader((dir / runs / (name + ".h5")).string()).measurement();
  }
  // The study table (CSV) without its wall-time columns.
  static std::string columns(const std::string& text) {
    std::string out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',', line.rfind(',') - 1)) + "\n";
    return out;
  }
  // The finished study in runs/ (its table `csv`) carried on from its
  // variants' summaries.
  void expect_summaries_stand_in(const std::string& csv) {
    // Only the variants' summaries kept (a study carried over from another
    // session): each read back from its summary, the same table.
    for (const char* name : {"reference", "same_physics", "interval_15", "rpm_100", "near_shell_0.3"}) {
      EXPECT_TRUE(fs::remove(dir / "runs" / fmt::format("{}.h5", name))) << name;
      EXPECT_TRUE(fs::exists(dir / "runs" / fmt::format("{}.summary.h5", name))) << name;
    }
    const Outcome kept = study(dir / "one", "runs");
    ASSERT_EQ(kept.rc, 0) << kept.err;
    for (const char* name : {"reference", "same_physics", "interval_15", "rpm_100", "near_shell_0.3"})
      EXPECT_TRUE(
          contains(kept.err, fmt::format("study: {} is done ({})", name, (dir / "runs" / fmt::format("{}.summary.h5", name)).string())))
          << kept.err;
    EXPECT_FALSE(contains(kept.err, "agitated bed: ")) << kept.err;
    EXPECT_EQ(slurp(dir / "runs" / "study.csv"), csv);
    // A variant from the common steady state still to run and the state gone
    // with the reference's run file: the reference runs again for it and
    // gives its summary's answers; the variant too.
    EXPECT_TRUE(fs::remove(dir / "runs" / "reference_steady_state.h5"));
    EXPECT_TRUE(fs::remove(dir / "runs" / "interval_15.summary.h5"));
    const Outcome again_ref = study(dir / "one", "runs");
    ASSERT_EQ(again_ref.rc, 0) << again_ref.err;
    EXPECT_TRUE(contains(again_ref.err, "study: reference is done (")) << again_ref.err;
    EXPECT_TRUE(contains(again_ref.err, "but the common steady state is not there: running it again")) << again_ref.err;
    EXPECT_TRUE(contains(again_ref.err, "interval_15 -> ")) << again_ref.err;
    EXPECT_FALSE(contains(again_ref.err, "rpm_100 -> ")) << again_ref.err;
    EXPECT_EQ(columns(slurp(dir / "runs" / "study.csv")), columns(csv));
    // A run file that cannot be read (a pointer file where a repository kept
    // only text) does not hide the variant's summary.
    std::ofstream(dir / "runs" / "interval_15.h5", std::ios::trunc) << "version https://git-lfs.github.com/spec/v1\n";
    const Outcome broken = study(dir / "one", "runs");
    ASSERT_EQ(broken.rc, 0) << broken.err;
    EXPECT_TRUE(contains(broken.err, fmt::format("study: interval_15 is done ({})", (dir / "runs" / "interval_15.summary.h5").string())))
        << broken.err;
    EXPECT_EQ(columns(slurp(dir / "runs" / "study.csv")), columns(csv));
  }
  double torque(const std::string& runs, const std::string& name) {
    return h5::File::open((dir / runs / (name + ".h5")).string()).read_scalar<double>("results/mean_impeller_torque_z_Nm");
  }
};

TEST_F(BedStudy, VariantsFromTheCommonSteadyStateAndTheirOwn) {
  const Outcome a = study(dir / "one", "runs");
  ASSERT_EQ(a.rc, 0) << a.err;
  EXPECT_TRUE(contains(a.err, "same_physics -> ")) << a.err;
  EXPECT_TRUE(contains(a.err, "(from the common steady state; guard.overlap_warning=0.06)")) << a.err;
  EXPECT_TRUE(contains(a.err, "(its own settling and spin-up; impeller.rpm=100)")) << a.err;
  // The common steady state is exact: the same bed measured the same way gives the same bits.
  const auto ref = systems("runs", "reference"), same = systems("runs", "same_physics"), rpm = systems("runs", "rpm_100");
  // The near list's shell changes which pairs are tested, never a force: the reference's bits.
  EXPECT_TRUE(contains(a.err, "(from the common steady state; lists.near_shell_fraction=0.3)")) << a.err;
  const auto shell = systems("runs", "near_shell_0.3");
  ASSERT_EQ(shell.size(), 9u);
  EXPECT_EQ(torque("runs", "near_shell_0.3"), torque("runs", "reference"));
  ASSERT_EQ(ref.size(), 9u);
  ASSERT_EQ(same.size(), 9u);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    EXPECT_GT(ref[k].W_one_revolution_percent, 0) << k;
    EXPECT_EQ(same[k].W_one_revolution_percent, ref[k].W_one_revolution_percent) << k;
    EXPECT_EQ(same[k].cell_tau_D_Pa, ref[k].cell_tau_D_Pa) << k;
    EXPECT_EQ(shell[k].cell_tau_D_Pa, ref[k].cell_tau_D_Pa) << k;
    EXPECT_NE(rpm[k].W_one_revolution_percent, ref[k].W_one_revolution_percent) << k;
  }
  EXPECT_EQ(torque("runs", "same_physics"), torque("runs", "reference"));
  EXPECT_EQ(systems("runs", "interval_15")[0].intervals, 24);
  const std::string csv = slurp(dir / "runs" / "study.csv");
  EXPECT_EQ(csv.rfind(kStudyCsvHeader, 0), 0u);
  EXPECT_TRUE(contains(csv, "\nsame_physics,steady state,")) << csv;
  EXPECT_TRUE(contains(csv, "\ninterval_15,steady state,")) << csv;
  EXPECT_TRUE(contains(csv, "\nrpm_100,own spin-up,")) << csv;
  EXPECT_TRUE(contains(slurp(dir / "runs" / "study.md"), "| same_physics | guard.overlap_warning=0.06 | steady state |"));
  // Again: every run is read back, nothing simulated, the same table; a
  // summary that is missing beside its run file is written from it.
  ASSERT_TRUE(fs::remove(dir / "runs" / "rpm_100.summary.h5"));
  const Outcome b = study(dir / "one", "runs");
  EXPECT_TRUE(fs::exists(dir / "runs" / "rpm_100.summary.h5"));
  ASSERT_EQ(b.rc, 0) << b.err;
  for (const char* name : {"reference", "same_physics", "interval_15", "rpm_100", "near_shell_0.3"})
    EXPECT_TRUE(contains(b.err, fmt::format("study: {} is done", name))) << b.err;
  EXPECT_FALSE(contains(b.err, "agitated bed: ")) << b.err;
  EXPECT_EQ(slurp(dir / "runs" / "study.csv"), csv);
  expect_summaries_stand_in(csv);
  // Two ranks share the variants (k % 2); rank 0 writes the same table
  // (the wall-time columns aside).
  Outcome r1;
  std::thread other([&] { r1 = study(dir / "rank1", "ranks", "OMPI_COMM_WORLD_RANK=1 OMPI_COMM_WORLD_SIZE=2 "); });
  const Outcome r0 = study(dir / "rank0", "ranks", "OMPI_COMM_WORLD_RANK=0 OMPI_COMM_WORLD_SIZE=2 ");
  other.join();
  ASSERT_EQ(r0.rc, 0) << r0.err;
  ASSERT_EQ(r1.rc, 0) << r1.err;
  EXPECT_TRUE(contains(r1.err, "same_physics -> ")) << r1.err;
  EXPECT_FALSE(contains(r1.err, "interval_15 -> ")) << r1.err;
  EXPECT_TRUE(contains(r0.err, "interval_15 -> ")) << r0.err;
  EXPECT_TRUE(contains(r0.out, "study: 5 variants")) << r0.out;
  EXPECT_EQ(columns(slurp(dir / "ranks" / "study.csv")), columns(csv));
}

// A float variant starts from the double reference's common steady state,
// converted: its torque's first measured samples follow the reference's to
// float's rounding of the positions (test_float_bed), then drift.
TEST_F(BedStudy, FloatVariantStartsFromTheCommonSteadyStateConverted) {
  std::ofstream(dir / "study.toml", std::ios::trunc)
      << "[study]\nrevolutions = 0.02\n[[variant]]\nname = \"float\"\nrun.precision = \"float\"\n";
  const Outcome a = study(dir / "float", "float_runs");
  ASSERT_EQ(a.rc, 0) << a.err;
  EXPECT_TRUE(contains(a.err, "(from the common steady state; run.precision=float)")) << a.err;
  const auto measured_torque = [&](const std::string& name) {
    const h5::File f = h5::File::open((dir / "float_runs" / (name + ".h5")).string());
    EXPECT_EQ(f.read_string("config/run.precision"), name == "float" ? "float" : "double");
    std::vector<double> phase(f.rows("timeseries/phase")), tz(phase.size()), out;
    f.read("timeseries/phase", phase.data(), phase.size());
    f.read("timeseries/impeller_torque_z_Nm", tz.data(), tz.size());
    for (std::size_t k = 0; k < phase.size(); ++k)
      if (phase[k] == 1) out.push_back(tz[k]);
    return out;
  };
  const std::vector<double> ref = measured_torque("reference"), flt = measured_torque("float");
  ASSERT_GE(ref.size(), 5u);
  ASSERT_EQ(flt.size(), ref.size());
  // (Against the torque's RMS over the window, measured 0.13 % of it with
  // Clang: a few samples' own RMS can be near zero, and GCC's portable
  // kernels were 2.06 % of the first three's.)
  double rms = 0;
  const double worst = first_difference_over_rms(flt, ref, 3, &rms);
  std::printf("first 3 measured samples: largest |float - double| = %.3g of the RMS torque %.4g N m\n", worst, rms);
  EXPECT_LT(worst, 0.02);
  EXPECT_NE(flt, ref);
  EXPECT_TRUE(contains(slurp(dir / "float_runs" / "study.csv"), "\nfloat,steady state,"));
}

TEST_F(BedStudy, BadStudyFilesAreRefusedByVariantAndKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[[variant]]\nname = \"a\"\nimpeller.speed = 5\n", "variant 1 (a): unknown key impeller.speed"},
      {"[[variant]]\nname = \"a\"\nimpeller.rpm = -5\n", "impeller.rpm"},
      {"[[variant]]\nname = \"a\"\nimpeller.rpm = 90\n[[variant]]\nname = \"a\"\nimpeller.rpm = 80\n",
       "variant 2: the name \"a\" is taken"},
      {"[[variant]]\nimpeller.rpm = 90\n", "variant 1: needs name = \"...\""},
      {"[[variant]]\nname = \"../x\"\nimpeller.rpm = 90\n", "variant 1: needs name"},
      {"[[variant]]\nname = \"reference.summary\"\nimpeller.rpm = 90\n", "variant 1: the name \"reference.summary\" would name one of"},
      {"[[variant]]\nname = \"a\"\nimpeller.rpm = 78\n", "variant 1 (a): changes nothing of the reference"},
      {"[study]\nrevolutions = 0\n[[variant]]\nname = \"a\"\nimpeller.rpm = 90\n", "study.revolutions = 0 out of (0, 100] rev"},
      {"[study]\nwindow = 1\n", "unknown key study.window"},
      {"[study]\nrevolutions = 1\n", "no [[variant]]"},
      {"[variants]\n", "unknown top-level key 'variants'"}};
  for (const auto& [text, message] : cases) {
    std::ofstream(dir / "study.toml", std::ios::trunc) << text;
    const Outcome o = study(dir / "bad", "bad_runs");
    EXPECT_EQ(o.rc, 3) << text << o.err;
    EXPECT_TRUE(contains(o.err, message)) << text << "\n" << o.err;
    EXPECT_FALSE(fs::exists(dir / "bad_runs" / "reference.h5")) << text;
  }
}

// The project's own study files read against the reference scene: every
// key is known, every variant changes something; the measurement knobs
// start from the common steady state, the scene's inputs and the numerics
// do not.
TEST(BedStudyFiles, TheProjectsStudiesRead) {
  const fs::path dir = scratch_dir("bed_study_files");
  const fs::path studies = MIXSTRESS_STUDIES_DIR;
  BedConfig fine;
  fine.dt_s = 0, fine.dt_over_tc = 0.02;  // trade_numerics.toml's reference
  for (const auto& [file, ref, variants, from_steady] :
       {std::tuple{"trade_measurement.toml", BedConfig{}, 5, true}, std::tuple{"tornado_scene.toml", BedConfig{}, 11, false},
        std::tuple{"trade_numerics.toml", fine, 14, false}}) {
    const auto plan = read_bed_study((studies / file).string(), ref, dir.string());
    ASSERT_EQ(plan.size(), std::size_t(variants + 1)) << file;
    for (std::size_t k = 1; k < plan.size(); ++k)  // (the near shell changes no force; float starts from the state converted)
      EXPECT_EQ(plan[k].from_steady_state, from_steady || plan[k].name == "near_shell_0.3" || plan[k].name == "float")
          << file << ": " << plan[k].name;
  }
}

}  // namespace
}  // namespace mixstress::testing
