// The binaries as a hostile user meets them: every numeric flag refused when
// it is NaN, inf, not a number or not an integer where a count is meant, by
// name, with the usage exit code, the message on stderr and nothing written;
// outputs checked before any work (a missing or unwritable folder, a folder
// as the output, a file that is not ours, a checkpoint of another run); and
// on a small bed, the physics guards (overlap, settling at its cap, a
// particle leaving the vessel) and a full disk.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "host/png_tag.hpp"
#include "host/bed_config.hpp"
#include "host/errors.hpp"
#include "host/hdf5_file.hpp"
#include "flip_bytes.hpp"
#include "run_binary.hpp"
#include "scratch_dir.hpp"

namespace mixstress::testing {
namespace {

namespace fs = std::filesystem;

// A flag's bad value: refused with the usage code, named on stderr, stdout
// empty, nothing written.
void expect_usage_error(const std::string& binary, const std::string& flag, const std::string& value, const std::string& says,
                        const fs::path& dir, const std::string& rest = "") {
  const Outcome o = run(binary, flag + " " + value + " " + rest, dir);
  EXPECT_EQ(o.rc, kExitUsage) << flag << " " << value << ": " << o.err;
  EXPECT_TRUE(contains(o.err, flag)) << flag << " " << value << " is not named: " << o.err;
  EXPECT_TRUE(contains(o.err, says)) << flag << " " << value << ": " << o.err;
  EXPECT_TRUE(o.out.empty()) << flag << " " << value << " printed on stdout: " << o.out;
  EXPECT_EQ(files_left(dir), 0) << flag << " " << value << " left a file";
}

TEST(Refusals, AgitatedBedEveryNumericFlag) {
  const fs::path dir = scratch_dir("refuse_bed");
  std::vector<std::pair<std::string, bool>> flags;  // flag, integer
  for (const auto& p : bed_params())
    if (!p.flag.empty()) flags.push_back({p.flag, p.integer});
  ASSERT_GE(flags.size(), 20u);
  flags.push_back({"--sweep-d-med-mm", false});
  flags.push_back({"--sectors-deg", false});
  flags.push_back({"--divisions", true});
  for (const auto& [flag, integer] : flags) {
    expect_usage_error(MIXSTRESS_AGITATED_BED, flag, "nan", "not a number", dir);
    expect_usage_error(MIXSTRESS_AGITATED_BED, flag, "inf", "not finite", dir);
    expect_usage_error(MIXSTRESS_AGITATED_BED, flag, "fast", "'fast' is not a number", dir);
    if (integer) expect_usage_error(MIXSTRESS_AGITATED_BED, flag, "1.5", "not an integer", dir);
  }
  // Ranges that are true: rpm 0 never ends a revolution; a span past 0.854
  // gives a negative smallest diameter at 3 sigma; the bound is printed
  // short (not 309 digits).
  expect_usage_error(MIXSTRESS_AGITATED_BED, "--d-med-mm", "NaN", "NaN is not a number", dir);
  expect_usage_error(MIXSTRESS_AGITATED_BED, "--dt", "-1e999", "-1e999 is not finite", dir);
  expect_usage_error(MIXSTRESS_AGITATED_BED, "--rpm", "0", "(0, 2000] rev/min", dir);
  expect_usage_error(MIXSTRESS_AGITATED_BED, "--span", "0.86", "[0, 0.85]", dir);
  expect_usage_error(MIXSTRESS_AGITATED_BED, "--seed", "-1", "-1 is out of range [0, 4e+09] (an integer)", dir);
  expect_usage_error(MIXSTRESS_AGITATED_BED, "--sectors-deg", "10,nan", "not a number", dir);
  expect_usage_error(MIXSTRESS_AGITATED_BED, "--no-such-flag", "1", "", dir);
}

TEST(Refusals, BenchMixerEveryNumericFlag) {
  const fs::path dir = scratch_dir("refuse_bench");
  for (const char* flag : {"--hub-radius-mm",
                           "--root-radius-mm",
                           "--tip-radius-mm",
                           "--blade-bottom-mm",
                           "--blade-top-mm",
                           "--blade-thickness-mm",
                           "--tip-angle-deg",
                           "--shaft-radius-mm",
                           "--shaft-bottom-mm",
                           "--particles",
                           "--diameter-mm",
                           "--rpm",
                           "--dt",
                           "--skin-mm",
                           "--near-shell",
                           "--threads",
                           "--repeats",
                           "--steps",
                           "--stir-time",
                           "--settle-max",
                           "--seed"}) {
    expect_usage_error(MIXSTRESS_BENCH_MIXER, flag, "nan", "not a number", dir);
    expect_usage_error(MIXSTRESS_BENCH_MIXER, flag, "inf", "not finite", dir);
  }
  for (const char* v : {"0", "-1"}) expect_usage_error(MIXSTRESS_BENCH_MIXER, "--skin-mm", v, "out of range", dir);
  expect_usage_error(MIXSTRESS_BENCH_MIXER, "--tip-radius-mm", "-5", "out of range", dir);
  expect_usage_error(MIXSTRESS_BENCH_MIXER, "--seed", "-1", "out of range", dir);
  expect_usage_error(MIXSTRESS_BENCH_MIXER, "--particles", "1.5", "not an integer", dir);
  expect_usage_error(MIXSTRESS_BENCH_MIXER, "--csv", "''", "empty path", dir);
  expect_usage_error(MIXSTRESS_BENCH_MIXER, "--state", "''", "empty path", dir);
  expect_usage_error(MIXSTRESS_BENCH_MIXER, "--contact", "grip=1", "'grip=1' is not KEY=VALUE with KEY one of kn_particle_N_m", dir);
  expect_usage_error(MIXSTRESS_BENCH_MIXER, "--contact", "sliding_friction", "is not KEY=VALUE", dir);
  expect_usage_error(MIXSTRESS_BENCH_MIXER, "--contact", "sliding_friction=nan", "sliding_friction = nan is not a number", dir);
  expect_usage_error(MIXSTRESS_BENCH_MIXER, "--contact", "restitution=2", "restitution = 2 is out of range [0.01, 1]", dir);
}

TEST(Refusals, RenderRunEveryNumericFlag) {
  const fs::path dir = scratch_dir("refuse_render");
  for (const char* flag : {"--snapshot", "--system", "--cell", "--range-lo", "--range-hi", "--every-deg", "--slice-z-mm",
                           "--slice-thickness-mm", "--particles", "--frames"}) {
    expect_usage_error(MIXSTRESS_RENDER_RUN, flag, "nan", "not a number", dir, "run.h5");
    expect_usage_error(MIXSTRESS_RENDER_RUN, flag, "inf", "not finite", dir, "run.h5");
  }
  expect_usage_error(MIXSTRESS_RENDER_RUN, "--snapshot", "-1", "out of range", dir, "run.h5");
  expect_usage_error(MIXSTRESS_RENDER_RUN, "--system", "-1", "out of range", dir, "run.h5");
  expect_usage_error(MIXSTRESS_RENDER_RUN, "--cell", "0", "out of range", dir, "run.h5");
  expect_usage_error(MIXSTRESS_RENDER_RUN, "--out", "''", "empty path", dir, "run.h5");
  {
    // (--picture takes several words: the run file goes first.)
    const Outcome o = run(MIXSTRESS_RENDER_RUN, "run.h5 --picture fancy", dir);
    EXPECT_EQ(o.rc, kExitUsage) << o.err;
    EXPECT_TRUE(contains(o.err, "--picture: unknown picture 'fancy'")) << o.err;
  }
  expect_usage_error(MIXSTRESS_RENDER_RUN, "--mapper", "fancy", "'fancy' unknown", dir, "run.h5");
}

// Outputs are checked before any work: each of these ends within a second
// with the I/O (or input) code, the file that was there unchanged.
TEST(Refusals, OutputsCheckedBeforeTheWork) {
  const fs::path dir = scratch_dir("refuse_outputs");
  auto expect_refused = [&](const std::string& args, int code, const std::string& says) {
    const auto t0 = std::chrono::steady_clock::now();
    const Outcome o = run(MIXSTRESS_AGITATED_BED, args, dir);
    EXPECT_EQ(o.rc, code) << args << ": " << o.err;
    EXPECT_TRUE(contains(o.err, says)) << args << ": " << o.err;
    EXPECT_TRUE(contains(o.err, "[error]")) << args << ": " << o.err;
    EXPECT_TRUE(o.out.empty()) << args << ": " << o.out;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30) << args;
  };
  expect_refused("--output /nonexistent-folder/x.h5", kExitIo, "/nonexistent-folder does not exist");
  fs::create_directories(dir / "a_folder");
  expect_refused("--output a_folder", kExitIo, "is a folder");
  { std::ofstream(dir / "a_file") << "x"; }
  expect_refused("--output a_file/x.h5", kExitIo, "is not a folder");
  { std::ofstream(dir / "notes.h5") << "my notes, not a run file"; }
  expect_refused("--output notes.h5", kExitIo, "not overwritten");
  EXPECT_EQ(slurp(dir / "notes.h5"), "my notes, not a run file");
  // A checkpoint of another run beside the output is not deleted by a new run.
  { std::ofstream(dir / "run.checkpoint.h5") << "another scene's checkpoint"; }
  expect_refused("--output run.h5", kExitIo, "run.checkpoint.h5 exists and is not a checkpoint of this run");
  EXPECT_EQ(slurp(dir / "run.checkpoint.h5"), "another scene's checkpoint");
  EXPECT_FALSE(fs::exists(dir / "run.h5"));
  // A sweep checks every case's files before its first case runs.
  { std::ofstream(dir / "sw_d4mm_report.html") << "my page"; }
  expect_refused("--output sw.h5 --sweep-d-med-mm 3,4", kExitIo, "sw_d4mm_report.html");
  EXPECT_FALSE(fs::exists(dir / "sw_d3mm.h5"));
  EXPECT_EQ(slurp(dir / "sw_d4mm_report.html"), "my page");
  // An empty scene file or a folder would start the 50-minute reference case.
  { std::ofstream(dir / "empty.toml"); }
  expect_refused("--scene empty.toml --output r.h5", kExitInput, "empty.toml: the file is empty");
  expect_refused("--scene a_folder --output r.h5", kExitInput, "a_folder: not a file");
  { std::ofstream(dir / "nan.toml") << "[impeller]\nrpm = nan\n"; }
  expect_refused("--scene nan.toml --output r.h5", kExitInput, "impeller.rpm = nan is not a number");
  { std::ofstream(dir / "seed.toml") << "[bed]\nseed = 1.5\n"; }
  expect_refused("--scene seed.toml --output r.h5", kExitInput, "bed.seed = 1.5 is not an integer");
  // bench_mixer: an agitated-bed file or a foreign table is never its cache.
  const Outcome b = run(MIXSTRESS_BENCH_MIXER, "--state notes.h5 --steps 1", dir);
  EXPECT_EQ(b.rc, kExitIo) << b.err;
  EXPECT_TRUE(contains(b.err, "--state notes.h5")) << b.err;
  EXPECT_EQ(slurp(dir / "notes.h5"), "my notes, not a run file");
  const Outcome c = run(MIXSTRESS_BENCH_MIXER, "--csv notes.h5 --steps 1", dir);
  EXPECT_EQ(c.rc, kExitIo) << c.err;
  EXPECT_EQ(slurp(dir / "notes.h5"), "my notes, not a run file");
  // Empty paths are not "not given"; hex and blanks are not numbers.
  {
    const fs::path clean = scratch_dir("refuse_paths");
    for (const char* flag : {"--output", "--settled-dir", "--resume", "--pictures", "--scene"})
      expect_usage_error(MIXSTRESS_AGITATED_BED, flag, "''", "an empty path", clean);
    expect_usage_error(MIXSTRESS_AGITATED_BED, "--rpm", "0x10", "'0x10' is not a number", clean);
    expect_usage_error(MIXSTRESS_AGITATED_BED, "--rpm", "' 10'", "' 10' is not a number", clean);
  }
  // Values in range whose combination cannot work are refused before work.
  expect_refused("--d-med-mm 0.1 --output r.h5", kExitInput, "more than the 5e+06 this program takes");
  expect_refused("--dt 1e-12 --output r.h5", kExitInput, "more than 1e+09");
  { std::ofstream(dir / "sparse.toml") << "[output]\nsample_interval_s = 10\n"; }
  expect_refused("--scene sparse.toml --output r.h5", kExitInput, "output.sample_interval_s = 10 s leaves fewer than 10 samples");
  { std::ofstream(dir / "high.toml") << "[impeller]\nblade_bottom_mm = 499\nblade_top_mm = 500\n"; }
  expect_refused("--scene high.toml --output r.h5", kExitInput, "impeller.blade_top_mm = 500 mm lies above the simulated space");
  EXPECT_FALSE(fs::exists(dir / "r.h5"));
  // bench_mixer's state and table are two files.
  const Outcome same = run(MIXSTRESS_BENCH_MIXER, "--state t.csv --csv t.csv --steps 1", dir);
  EXPECT_EQ(same.rc, kExitUsage) << same.err;
  EXPECT_TRUE(contains(same.err, "--state and --csv name the same file")) << same.err;
  const Outcome dotted = run(MIXSTRESS_BENCH_MIXER, "--state t.csv --csv ./t.csv --steps 1", dir);  // one file by two names
  EXPECT_EQ(dotted.rc, kExitUsage) << dotted.err;
  EXPECT_TRUE(contains(dotted.err, "--state and --csv name the same file, t.csv (./t.csv)")) << dotted.err;
  // A sweep resumes its cases itself: a --resume beside it is refused, not ignored.
  expect_refused("--sweep-d-med-mm 3 --resume x.h5", kExitUsage, "a sweep resumes its interrupted cases by itself");
  // The bed too large for its vessel to settle is refused before filling.
  expect_refused("--bed-mass-kg 100 --d-med-mm 20 --output r.h5", kExitInput, "too long for settle.max_time_s");
}

// About 2,000 spheres of 4 mm, a coarse step and a short run (as in
// test_agitated_bed): a few seconds a run.
const char* kSmallBed = R"([bed]
mass_kg = 0.087
median_diameter_mm = 4
[time]
dt_s = 0
dt_over_tc = 0.1
max_spinup_revolutions = 0.03
revolutions = 0.02
[settle]
ke_per_particle_J = 1e-7
max_time_s = 0.3
[output]
snapshot_interval_rev = 0.01
sample_interval_s = 2e-4
)";

struct SmallBed : ::testing::Test {
  fs::path dir;
  void SetUp() override {
    dir = scratch_dir("refuse_small_bed");
    std::ofstream(dir / "small.toml") << kSmallBed;
  }
  Outcome bed(const std::string& args, const std::string& prefix = "") {
    return run(MIXSTRESS_AGITATED_BED, "--scene small.toml --no-pictures --settled-dir settled " + args, dir, prefix);
  }
};

// The overlap guard: past the warning level a warning naming time and
// place, in the run file too; past the error level an error with the
// physics code and a checkpoint written first.
TEST_F(SmallBed, OverlapGuard) {
  const Outcome w = bed("--output w.h5 --overlap-warning 0.001");
  ASSERT_EQ(w.rc, 0) << w.err;
  EXPECT_TRUE(contains(w.err, "beyond guard.overlap_warning = 0.001")) << w.err;
  EXPECT_TRUE(contains(w.err, "deepest now: particle")) << w.err;
  EXPECT_TRUE(contains(w.out, "warnings: 1")) << w.out;
  EXPECT_TRUE(contains(h5::File::open((dir / "w.h5").string()).read_string("results/warnings"), "overlap_warning"));
  // bench_mixer does not take an agitated-bed run file for its state cache.
  const std::string run_bytes = slurp(dir / "w.h5");
  const Outcome b = run(MIXSTRESS_BENCH_MIXER, "--state w.h5 --steps 1", dir);
  EXPECT_EQ(b.rc, kExitIo) << b.err;
  EXPECT_TRUE(contains(b.err, "--state w.h5")) << b.err;
  EXPECT_EQ(slurp(dir / "w.h5"), run_bytes);
  // render_run does not replace a file of a picture's name that is not a PNG.
  fs::create_directories(dir / "pics");
  { std::ofstream(dir / "pics" / "torque.png") << "mine"; }
  const Outcome r = run(MIXSTRESS_RENDER_RUN, "w.h5 --picture torque --out pics --size 320x240", dir);
  EXPECT_EQ(r.rc, kExitIo) << r.err;
  EXPECT_TRUE(contains(r.err, "not a PNG is in the way")) << r.err;
  EXPECT_EQ(slurp(dir / "pics" / "torque.png"), "mine");
  // Nor a PNG that someone else made (ours carry a Software chunk): refused
  // before drawing, by name; ours are replaced.
  const std::string foreign_png = std::string("\x89PNG\r\n\x1a\n", 8) + std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  { std::ofstream(dir / "pics" / "torque.png", std::ios::binary) << foreign_png; }
  const Outcome f = run(MIXSTRESS_RENDER_RUN, "w.h5 --picture torque --out pics --size 320x240", dir);
  EXPECT_EQ(f.rc, kExitIo) << f.err;
  EXPECT_TRUE(contains(f.err, "pics/torque.png: a file of that name that is a PNG not written by mixstress is in the way")) << f.err;
  EXPECT_EQ(slurp(dir / "pics" / "torque.png"), foreign_png);
  fs::remove(dir / "pics" / "torque.png");
  { std::ofstream(dir / "pics" / "Mine.PNG", std::ios::binary) << foreign_png; }  // (any case of the extension)
  const Outcome upper = run(MIXSTRESS_RENDER_RUN, "--benchmark --frames 1 --particles 100 --out pics", dir);
  EXPECT_EQ(upper.rc, kExitIo) << upper.err;
  EXPECT_TRUE(contains(upper.err, "pics/Mine.PNG: a file of that name that is a PNG not written by mixstress")) << upper.err;
  EXPECT_FALSE(fs::exists(dir / "pics" / "bench_view.png"));
  fs::remove(dir / "pics" / "Mine.PNG");
  for (int k = 0; k < 2; ++k) {
    const Outcome ours = run(MIXSTRESS_RENDER_RUN, "w.h5 --picture torque --out pics --size 320x240", dir);
    EXPECT_EQ(ours.rc, 0) << ours.err;
    EXPECT_TRUE(png_is_ours((dir / "pics" / "torque.png").string()));
  }
  const Outcome e = bed("--output e.h5 --overlap-warning 0.0005 --overlap-error 0.001");
  EXPECT_EQ(e.rc, kExitPhysics) << e.err;
  EXPECT_TRUE(contains(e.err, "beyond guard.overlap_error = 0.001")) << e.err;
  EXPECT_TRUE(contains(e.err, "checkpoint written to e.checkpoint.h5")) << e.err;
  EXPECT_TRUE(fs::exists(dir / "e.checkpoint.h5"));
  EXPECT_FALSE(fs::exists(dir / "e.h5"));
  // The checkpoint is this run's: a new run with the same output is refused
  // rather than replacing it, and --resume is the way on.
  const Outcome again = bed("--output e.h5 --overlap-warning 0.0005 --overlap-error 0.001");
  EXPECT_EQ(again.rc, kExitIo) << again.err;
  EXPECT_TRUE(contains(again.err, "--resume e.checkpoint.h5")) << again.err;
  // 256 bytes flipped in the checkpoint's middle: --resume refuses it, naming
  // the file and the dataset, and writes nothing.
  flip_middle(dir / "e.checkpoint.h5", 256);
  const Outcome bad = bed("--output e.h5 --overlap-error 2 --overlap-warning 1 --resume e.checkpoint.h5");
  EXPECT_EQ(bad.rc, kExitInput) << bad.err;
  EXPECT_TRUE(contains(bad.err, "e.checkpoint.h5: dataset")) << bad.err;
  EXPECT_TRUE(contains(bad.err, "fails its checksum")) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "e.h5"));
}

// Friction at and above 1 locks spheres between the blades and the base,
// and the blade, turning at its set speed, presses them in ever deeper (the
// mechanism: test_friction's HighFriction tests). Before the guard this ejected
// particles at 7-46 m/s; now the run is warned of at the start and stopped by
// the overlap guard, with a checkpoint, long before anything leaves.
TEST_F(SmallBed, HighFrictionIsStoppedByTheOverlapGuard) {
  for (const char* mu : {"1", "2", "10"}) {
    std::string scene = kSmallBed;
    scene.replace(scene.find("[time]"), 6, std::string("[contact]\nsliding_friction = ") + mu + "\n[time]");
    scene.replace(scene.find("revolutions = 0.02"), 18, "revolutions = 0.3");
    std::ofstream(dir / "mu.toml", std::ios::trunc) << scene;
    fs::remove(dir / "mu.checkpoint.h5");
    const Outcome o = run(MIXSTRESS_AGITATED_BED, "--scene mu.toml --no-pictures --settled-dir settled --output mu.h5", dir);
    EXPECT_EQ(o.rc, kExitPhysics) << mu << ": " << o.err;
    EXPECT_TRUE(contains(o.err, std::string("contact.sliding_friction = ") + mu + ": from about 0.8")) << o.err;
    EXPECT_TRUE(contains(o.err, "beyond guard.overlap_error = 0.25")) << mu << ": " << o.err;
    EXPECT_FALSE(contains(o.err, "left the domain")) << mu << ": " << o.err;
    EXPECT_TRUE(fs::exists(dir / "mu.checkpoint.h5")) << mu;
  }
}

// bench_mixer on a tiny bed, on two threads only: no 1-thread run to
// compare with, so the speed-up fields are empty, never NaN.
TEST(Refusals, BenchMixerWritesNoNaN) {
  const fs::path dir = scratch_dir("bench_nan");
  const Outcome o =
      run(MIXSTRESS_BENCH_MIXER, "--particles 300 --steps 50 --stir-time 0.001 --settle-max 0.01 --threads 2 --csv b.csv", dir);
  ASSERT_EQ(o.rc, 0) << o.err;
  const std::string csv = slurp(dir / "b.csv");
  EXPECT_FALSE(contains(csv, "nan")) << csv;
  EXPECT_TRUE(contains(csv, "\n2,50,")) << csv;
}

// bench_mixer's stirred-state cache holds the contact parameters in its key:
// a state stirred with other contacts (a changed default, or --contact) is
// settled and stirred anew, not reused; the same inputs reuse it.
TEST(Refusals, BenchMixerStateOfOtherContactsIsNotReused) {
  const fs::path dir = scratch_dir("bench_state_key");
  const std::string tiny = "--particles 300 --steps 20 --stir-time 0.001 --settle-max 0.01 --threads 1 --state s.h5 --csv t.csv ";
  auto positions = [&](const std::string& file) {  // of the stirred state saved
    const h5::File f = h5::File::open((dir / file).string());
    std::vector<double> x(3 * f.rows("particles/position"));
    f.read("particles/position", x.data(), x.size());
    return x;
  };
  const Outcome first = run(MIXSTRESS_BENCH_MIXER, tiny, dir);
  ASSERT_EQ(first.rc, 0) << first.err;
  EXPECT_TRUE(contains(first.out, "stirred state saved to s.h5")) << first.out;
  const std::vector<double> spec = positions("s.h5");
  ASSERT_EQ(spec.size(), 900u);
  const Outcome again = run(MIXSTRESS_BENCH_MIXER, tiny, dir);
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_TRUE(contains(again.out, "stirred state loaded from s.h5")) << again.out;
  // A softer vessel (the bed falls onto its base in the 10 ms of settling).
  const Outcome other = run(MIXSTRESS_BENCH_MIXER, tiny + "--contact kn_vessel_N_m=2e5", dir);
  ASSERT_EQ(other.rc, 0) << other.err;
  EXPECT_FALSE(contains(other.out, "stirred state loaded")) << other.out;
  EXPECT_TRUE(contains(other.out, "the stirred state in s.h5 is of other inputs: settling and stirring anew")) << other.out;
  EXPECT_TRUE(contains(other.out, "stirred state saved to s.h5")) << other.out;
  EXPECT_NE(positions("s.h5"), spec);  // the parameter reached the contacts
  const std::string key = h5::File::open((dir / "s.h5").string()).read_string("scene_key");
  EXPECT_TRUE(contains(key, "contact.kn_vessel_N_m=200000")) << key;
  EXPECT_TRUE(contains(key, "contact.sliding_friction=0.5")) << key;
  // Back to the spec's contacts: the state of the softer vessel is not
  // theirs; stirred anew, it is the first state again, bit for bit.
  const Outcome back = run(MIXSTRESS_BENCH_MIXER, tiny, dir);
  ASSERT_EQ(back.rc, 0) << back.err;
  EXPECT_FALSE(contains(back.out, "stirred state loaded")) << back.out;
  EXPECT_EQ(positions("s.h5"), spec);
}

// Settling that ends at its time cap is a warning with the energy reached.
TEST_F(SmallBed, SettlingAtItsCapIsAWarning) {
  // A smaller bed and the shortest cap its fill allows: the energy target
  // cannot be reached in it.
  std::string scene = kSmallBed;
  for (auto [from, to] : {std::pair{"ke_per_particle_J = 1e-7", "ke_per_particle_J = 1e-15"},
                          {"max_time_s = 0.3", "max_time_s = 0.2"},
                          {"mass_kg = 0.087", "mass_kg = 0.03"}})
    scene.replace(scene.find(from), std::string(from).size(), to);
  std::ofstream(dir / "cap.toml") << scene;
  const Outcome c = run(MIXSTRESS_AGITATED_BED, "--scene cap.toml --no-pictures --settled-dir settled --output cap.h5", dir);
  ASSERT_EQ(c.rc, 0) << c.err;
  EXPECT_TRUE(contains(c.err, "settling stopped at its time cap settle.max_time_s = 0.2 s")) << c.err;
  EXPECT_TRUE(contains(h5::File::open((dir / "cap.h5").string()).read_string("results/warnings"), "time cap"));
}

// A particle thrown out of the vessel (2000 rpm throws them metres high, far
// above the domain) stops the run with the physics code, after the run file
// of what was computed has been written.
TEST_F(SmallBed, ParticleLeavingStopsAfterTheRunFile) {
  const Outcome o = bed("--output fly.h5 --rpm 2000 --revolutions 2 --overlap-error 2 --overlap-warning 1");
  EXPECT_EQ(o.rc, kExitPhysics) << o.err;
  EXPECT_TRUE(contains(o.err, "left the domain")) << o.err;
  ASSERT_TRUE(fs::exists(dir / "fly.h5"));
  const h5::File f = h5::File::open((dir / "fly.h5").string());
  EXPECT_TRUE(contains(f.read_string("results/stopped_by"), "left the domain"));
  EXPECT_GT(f.rows("timeseries/time_s"), 10u);
}

// A full disk: periodic checkpoints that fail are warnings, the final write
// that fails is one message naming the file and the system's reason, no
// crash, no partial file, and the exit code of an I/O error.
TEST_F(SmallBed, FullDisk) {
  const fs::path full = dir / "full";
  fs::create_directories(full);
  if (::mount("tmpfs", full.c_str(), "tmpfs", 0, "size=512k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "; needs root): the full-disk case is not run";
  const Outcome o = bed("--output full/run.h5 --checkpoint-minutes 0.01");
  const int left = files_left(full);
  ::umount(full.c_str());
  EXPECT_EQ(left, 0) << "a partial file is left on the full disk";
  EXPECT_EQ(o.rc, kExitIo) << o.err;
  EXPECT_TRUE(contains(o.err, "No space left on device")) << o.err;
  EXPECT_TRUE(contains(o.err, "run.h5")) << o.err;
  EXPECT_LT(o.err.size(), 20000u) << "HDF5's error stacks are printed";
  // The periodic checkpoints failed first: named once, and the run went on
  // to its final write.
  const auto first = o.err.find("the periodic checkpoint could not be written");
  EXPECT_NE(first, std::string::npos) << o.err;
  EXPECT_EQ(o.err.find("the periodic checkpoint could not be written", first + 1), std::string::npos) << o.err;
  EXPECT_TRUE(contains(o.err, "cannot write dataset")) << o.err;
  EXPECT_TRUE(contains(o.err, "the end state could not be saved either")) << o.err;
}

}  // namespace
}  // namespace mixstress::testing
