// The agitated bed in float (run.precision = "float", the trade study's
// row): its own keys (no double cache or checkpoint is taken for it), the
// same bits on 1 and 2 threads and across a checkpoint, the run file in
// double, and answers close to the double run's.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "host/bed_config_file.hpp"
#include "host/bed_run.hpp"
#include "host/run_file.hpp"
#include "host/run_file_reader.hpp"
#include "scratch_dir.hpp"
#include "small_bed.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

namespace fs = std::filesystem;

BedConfig short_run(const fs::path& dir, const std::string& precision) {
  BedConfig c = small_bed_config(dir);
  c.precision = precision;
  c.max_spinup_revolutions = 0.03;
  c.revolutions = 0.02;
  c.snapshot_interval_rev = 0.01;
  c.sample_interval_s = 2e-4;
  c.output = (dir / ("run_" + precision + ".h5")).string();
  return c;
}

TEST(FloatBed, PrecisionIsInTheKeysAndChosenByName) {
  const auto dir = scratch_dir("float_bed_keys");
  std::ofstream(dir / "scene.toml") << "[run]\nprecision = \"float\"\n";
  BedConfig f;
  apply_scene_file((dir / "scene.toml").string(), f);
  EXPECT_EQ(f.precision, "float");
  // In the run's key and the steady state's (a float reference's state is
  // no double study's); not in the settled bed's: a float run stirs the bed
  // settled in double, converted.
  EXPECT_NE(run_key(f).find(" run.precision=float"), std::string::npos);
  EXPECT_NE(steady_state_key(f).find(" run.precision=float"), std::string::npos);
  EXPECT_EQ(settled_bed_key(f), settled_bed_key(BedConfig{}));
  // double is the default and absent from the keys: caches of before stay valid.
  BedConfig d;
  std::ofstream(dir / "scene.toml") << "[run]\nprecision = \"double\"\n";
  apply_scene_file((dir / "scene.toml").string(), d);
  EXPECT_EQ(run_key(d), run_key(BedConfig{}));
  EXPECT_EQ(settled_bed_key(d), settled_bed_key(BedConfig{}));
  const bool is_float = with_bed_model(
      f.contacts, [](auto m) { return std::is_same_v<typename decltype(m)::real, float>; }, f.precision);
  EXPECT_TRUE(is_float);
  std::ofstream(dir / "scene.toml") << "[run]\nprecision = \"half\"\n";
  const std::string m = message_of<InputError>([&] {
    BedConfig c;
    apply_scene_file((dir / "scene.toml").string(), c);
  });
  EXPECT_NE(m.find("run.precision = \"half\" must be \"double\" or \"float\""), std::string::npos) << m;
}

TEST(FloatBed, BitwiseAcrossThreadsAndACheckpointAndCloseToDouble) {
  const auto dir = scratch_dir("float_bed");
  const BedConfig c = short_run(dir, "float");
  omp_set_num_threads(2);
  BedRunControl<BedModel, float> plain;
  const BedResult a = run_agitated_bed(c, plain);
  ASSERT_TRUE(a.stopped_by.empty()) << a.stopped_by;
  ASSERT_FALSE(a.systems.empty());
  EXPECT_FALSE(a.settled.reused);

  // One thread, the settled bed read back (settled in float, under its key).
  omp_set_num_threads(1);
  const BedResult b = run_agitated_bed(c, plain);
  EXPECT_TRUE(b.settled.reused);
  EXPECT_TRUE(same_bits(a.final_position, b.final_position));
  EXPECT_TRUE(same_bits(a.run.series.torque_z_Nm, b.run.series.torque_z_Nm));
  EXPECT_TRUE(same_bits(a.measurement.state(), b.measurement.state()));

  // Stopped at a step with a checkpoint and resumed: the same end.
  BedRunControl<BedModel, float> stop;
  stop.checkpoint_path = (dir / "checkpoint.h5").string();
  stop.stop_at_step = 16000;
  EXPECT_TRUE(run_agitated_bed(c, stop).interrupted);
  BedRunControl<BedModel, float> resume;
  resume.resume_path = stop.checkpoint_path;
  omp_set_num_threads(2);
  const BedResult r = run_agitated_bed(c, resume);
  EXPECT_TRUE(same_bits(a.final_position, r.final_position));
  EXPECT_TRUE(same_bits(a.measurement.state(), r.measurement.state()));
  // A double run cannot continue the float checkpoint: refused by its key.
  BedRunControl<> wrong;
  wrong.resume_path = stop.checkpoint_path;
  const std::string m = message_of<InputError>([&] { run_agitated_bed(short_run(dir, "double"), wrong); });
  EXPECT_NE(m.find("run.precision=float"), std::string::npos) << m;

  // The run file holds double and names the precision.
  write_run_file(c.output, c, a);
  const RunFileReader file(c.output);
  EXPECT_EQ(file.config().precision, "float");
  EXPECT_EQ(h5::File::open(c.output).read_string("config/run.precision"), "float");

  // The double run of the same scene stirs the same settled bed (settled
  // in double, read back converted for float): its torque at first follows
  // the float run's to float's rounding, then drifts as a chaotic bed does;
  // the measured means agree as well as a window this short allows.
  const BedResult d = run_agitated_bed(short_run(dir, "double"), BedRunControl<>{});
  EXPECT_TRUE(d.settled.reused);
  EXPECT_EQ(d.settled.file, a.settled.file);
  EXPECT_EQ(d.settled.height_m, a.settled.height_m);
  const auto& ta = a.run.series.torque_z_Nm;
  const auto& td = d.run.series.torque_z_Nm;
  ASSERT_EQ(ta.size(), td.size());
  for (std::size_t k = 0; k < ta.size(); k += (k < 5 ? 1 : 10))
    std::printf("sample %3zu, revolution %.4f: torque %+.6f (float) %+.6f (double) N m\n", k, a.run.series.revolution[k], ta[k], td[k]);
  // Float rounds the positions to ~4 nm in this vessel, a fraction of a
  // percent of the overlaps: the first samples agree to 3 % of the torque's
  // RMS over the run (measured 0.9 % with Clang, 1.4 % with GCC and the
  // portable kernels; different beds differ by
  // about the RMS itself). The RMS of the run, not of the few samples:
  // theirs can be near zero.
  double rms = 0;
  const double worst = first_difference_over_rms(ta, td, 5, &rms);
  std::printf("first 5 samples: largest |float - double| = %.3g of the RMS torque %.4g N m\n", worst, rms);
  EXPECT_LT(worst, 0.03);
  EXPECT_FALSE(same_bits(a.final_position, d.final_position));
}

}  // namespace
}  // namespace mixstress::testing
