// The agitated-bed run end to end on a small bed: the run file, the settled-
// bed reuse and its invalidation, bitwise restart from a checkpoint, and bad
// scene files.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "host/bed_config_file.hpp"
#include "host/bed_run.hpp"
#include "host/run_file.hpp"
#include "host/sweep.hpp"
#include "flip_bytes.hpp"
#include "scratch_dir.hpp"
#include "small_bed.hpp"
#include "test_support.hpp"
#include "xdmf_check.hpp"

namespace mixstress::testing {
namespace {

namespace fs = std::filesystem;

// About 2,000 spheres of 4 mm in the spec's vessel, a coarse step and a short
// run: a few thousand steps after settling.
BedConfig small_bed(const fs::path& dir) {
  BedConfig c = testing::small_bed_config(dir);
  c.max_spinup_revolutions = 0.03;
  c.revolutions = 0.02;
  c.snapshot_interval_rev = 0.01;
  c.sample_interval_s = 2e-4;
  c.output = (dir / "run.h5").string();
  return c;
}

// Every estimator beside the headline, in the run file as in the result:
// the headline row is the systems' W; the stress estimators see the real
// contacts (the normal-only sum differs from the full one by the friction).
void expect_estimators(const h5::File& f, const BedResult& a) {
  const std::vector<EstimatorRow> rows = read_estimators(f);
  ASSERT_EQ(rows.size(), 8u);  // headline, 2 stress, velocity, stencil, sum; 15 deg with both sums
  ASSERT_EQ(rows.size(), a.estimators.size());
  const auto named = [&](const std::string& name) {
    for (const auto& r : rows)
      if (r.name == name) return r;
    ADD_FAILURE() << "no estimator row " << name;
    return rows[0];
  };
  const EstimatorRow normal = named("stress_estimator normal-only"), face = named("stress_estimator per-face");
  for (std::size_t k = 0; k < a.systems.size(); ++k) {
    EXPECT_EQ(rows[0].W_percent[k], a.systems[k].W_one_revolution_percent);
    EXPECT_EQ(rows[0].W_percent[k], a.estimators[0].W_percent[k]);
    EXPECT_NE(normal.cell_tau_D_max_Pa[k], rows[0].cell_tau_D_max_Pa[k]);
    EXPECT_GT(normal.cell_tau_D_max_Pa[k], 0.3 * rows[0].cell_tau_D_max_Pa[k]);
    EXPECT_LT(normal.cell_tau_D_max_Pa[k], 3 * rows[0].cell_tau_D_max_Pa[k]);
    EXPECT_GT(face.W_percent[k], 0);
    EXPECT_EQ(named("strain_stencil two-point").cell_tau_D_max_Pa[k], rows[0].cell_tau_D_max_Pa[k]);
  }
  EXPECT_EQ(named("interval 15 deg").interval_deg, 15);
  EXPECT_EQ(f.read_string("config/measurement.stress_estimator"), "full");
}

// The run file of run a: its results, configuration, snapshots (inside the
// vessel, the bed's mass, compressive contact stresses) and the nine
// measurement systems.
void expect_run_file(const BedConfig& c, const BedResult& a, const fs::path& dir) {
  write_run_file(c.output, c, a);
  ASSERT_TRUE(fs::exists(c.output));
  EXPECT_FALSE(fs::exists(c.output + ".part"));
  EXPECT_TRUE(fs::exists(dir / "run.xmf"));
  // The sidecar resolves: every snapshot's geometry and its 4 attributes
  // (contact stresses in each: a snapshot's step records them).
  const XdmfReport xmf = check_xdmf_file(dir / "run.xmf");
  EXPECT_TRUE(xmf.ok()) << xmf.text();
  EXPECT_EQ(xmf.data_items, 5 * int(a.snapshots.size()));
  const h5::File f = h5::File::open(c.output);
  EXPECT_EQ(f.read_scalar<std::int64_t>("results/particle_count"), static_cast<std::int64_t>(a.particles));
  EXPECT_DOUBLE_EQ(f.read_scalar<double>("results/bed_mass_kg"), a.bed_mass_kg);
  EXPECT_DOUBLE_EQ(f.read_scalar<double>("config/impeller.rpm"), 78);
  EXPECT_EQ(f.read_string("config/impeller.blade"), "retreat");
  EXPECT_EQ(f.read_string("config/contact.model"), "linear");
  EXPECT_GT(f.rows("timeseries/impeller_torque_z_Nm"), 10u);
  // Every particle of every snapshot is inside the vessel.
  const std::size_t n = f.rows("snapshots/00000/position_m");
  EXPECT_EQ(n, a.particles);
  std::vector<double> x(3 * n), r(n);
  f.read("snapshots/00001/position_m", x.data(), n, 3);
  f.read("snapshots/00001/radius_m", r.data(), n);
  double mass = 0;
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_LE(std::hypot(x[3 * i], x[3 * i + 1]), c.geometry.vessel_radius_m);
    EXPECT_GE(x[3 * i + 2], 0.0);
    mass += 1300 * 4.0 / 3 * M_PI * r[i] * r[i] * r[i];
  }
  EXPECT_NEAR(mass, a.bed_mass_kg, 1e-12);
  // Contact stresses were recorded: the bed's total compressive sigma_zz is
  // of the order of its weight times its height.
  std::vector<double> sigma(9 * n);
  f.read("snapshots/00001/contact_stress_Nm", sigma.data(), n, 9);
  double szz = 0;
  for (std::size_t i = 0; i < n; ++i) szz += sigma[9 * i + 8];
  const double weight_moment = a.bed_mass_kg * 9.81 * a.settled.height_m;
  EXPECT_LT(szz, -0.1 * weight_moment);
  EXPECT_GT(szz, -10 * weight_moment);
  // The nine measurement systems are in the file, with the cells that were
  // sampled holding particles and stresses.
  ASSERT_EQ(f.read_scalar<std::int32_t>("measurement/count"), 9);
  ASSERT_EQ(a.systems.size(), 9u);
  for (int k = 0; k < 9; ++k) {
    const std::string g = fmt::format("measurement/{:02d}", k);
    const int nd = f.read_scalar<std::int32_t>(g + "/divisions");
    EXPECT_EQ(nd, a.systems[k].system.divisions);
    EXPECT_EQ(f.rows(g + "/cell_tau_D_Pa"), std::size_t(nd * nd));
    EXPECT_EQ(f.rows(g + "/tau_D_Pa"), 72u);
    EXPECT_DOUBLE_EQ(f.read_scalar<double>(g + "/W_I1_percent"), a.systems[k].W_one_revolution_percent);
    EXPECT_GT(a.systems[k].W_one_revolution_percent, 0);
    // W begun at each interval boundary: the first is W_I=1 itself.
    std::vector<double> by_origin(72);
    ASSERT_EQ(f.rows(g + "/W_I1_by_origin_percent"), 72u);
    f.read(g + "/W_I1_by_origin_percent", by_origin.data(), 72);
    EXPECT_EQ(by_origin[0], a.systems[k].W_one_revolution_percent);
    EXPECT_GT(*std::max_element(by_origin.begin(), by_origin.end()), 0);
    EXPECT_GT(a.systems[k].particles_per_cell_mean, 0.5);
    EXPECT_GT(a.systems[k].cell_tau_D_Pa[0], 0);
  }
  expect_estimators(f, a);
}

// The sweep reads a finished case back from its run file (and only with the
// same inputs), and tabulates it.
void expect_sweep_reads(const BedConfig& c, const BedResult& a, const fs::path& dir) {
  SweepCase sc{4, "", {}, 0, 0};
  ASSERT_TRUE(read_sweep_case(c.output, run_key(c), sc));
  ASSERT_EQ(sc.systems.size(), 9u);
  for (int k = 0; k < 9; ++k) {
    EXPECT_EQ(sc.systems[k].W_I1_percent, a.systems[k].W_one_revolution_percent);
    EXPECT_EQ(sc.systems[k].Np_ave, a.systems[k].particles_per_cell_mean);
    EXPECT_EQ(sc.systems[k].divisions, a.systems[k].system.divisions);
  }
  EXPECT_EQ(sc.particles, double(a.particles));
  BedConfig other = c;
  other.geometry.rpm = 60;
  SweepCase none;
  EXPECT_FALSE(read_sweep_case(c.output, run_key(other), none));
  const std::string csv = (dir / "sweep.csv").string();
  write_sweep_csv(csv, {sc, sc});
  std::ifstream in(csv);
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  EXPECT_EQ(lines, 1 + 18);
  EXPECT_NE(sweep_tables({sc}).find(fmt::format("{:.4g}", sc.systems[4].W_I1_percent)), std::string::npos);
}

// Same inputs, another speed: the settled bed is reused, not settled again.
void expect_settled_bed_reused(const BedConfig& c, const BedResult& a, const BedRunControl<>& ctl) {
  BedConfig faster = c;
  faster.geometry.rpm = 100;
  const BedResult b = run_agitated_bed(faster, ctl);
  EXPECT_TRUE(b.settled.reused);
  EXPECT_EQ(b.settled.file, a.settled.file);
  EXPECT_EQ(b.settled.height_m, a.settled.height_m);
  // A changed input (the seed) settles a new bed.
  BedConfig reseeded = c;
  reseeded.seed = 2;
  reseeded.revolutions = 0.005;
  const BedResult d = run_agitated_bed(reseeded, ctl);
  EXPECT_FALSE(d.settled.reused);
  EXPECT_NE(d.settled.file, a.settled.file);
}

// Settling stopped part way is saved and continued by the next run with the
// same inputs, ending bitwise on the bed of an uninterrupted settling.
void expect_partial_settling_continues(const BedConfig& c, const BedResult& a, const fs::path& dir) {
  BedConfig p = c;
  p.settled_dir = (dir / "partial").string();
  int checks = 0;
  BedSim s1(3);
  build_bed_scene(s1, p);
  const SettledBed stopped = settled_bed(s1, p, nullptr, [&] { return ++checks == 3; });
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_TRUE(fs::exists(stopped.partial_file));
  EXPECT_FALSE(fs::exists(stopped.file));
  BedSim s2(3);
  build_bed_scene(s2, p);
  const SettledBed continued = settled_bed(s2, p);
  EXPECT_TRUE(continued.continued);
  EXPECT_FALSE(continued.interrupted);
  EXPECT_FALSE(fs::exists(continued.partial_file));
  BedSim ref(3);
  build_bed_scene(ref, c);
  load_state(ref, a.settled.file, settled_bed_key(c));
  EXPECT_TRUE(same_bits(s2.particles.position, ref.particles.position));
  EXPECT_TRUE(same_bits(s2.particles.velocity, ref.particles.velocity));
  EXPECT_EQ(continued.height_m, a.settled.height_m);
}

// Stop at a step with a checkpoint, resume from it: bitwise the same end.
void expect_bitwise_resume(const BedConfig& c, const BedResult& a, const fs::path& dir) {
  std::printf("uninterrupted run: %lld samples, %zu snapshots\n", static_cast<long long>(a.run.series.time_s.size()), a.snapshots.size());
  BedRunControl stop;
  stop.checkpoint_path = (dir / "checkpoint.h5").string();
  stop.stop_at_step = 16000;  // in the measured part, after the first snapshot
  const BedResult first = run_agitated_bed(c, stop);
  EXPECT_TRUE(first.interrupted);
  EXPECT_GE(first.snapshots.size(), 1u);
  EXPECT_LT(first.snapshots.size(), a.snapshots.size());
  ASSERT_TRUE(fs::exists(stop.checkpoint_path));
  BedRunControl resume;
  resume.resume_path = stop.checkpoint_path;
  const auto resumed_at = std::chrono::steady_clock::now();
  const BedResult second = run_agitated_bed(c, resume);
  // Its wall time counts the interrupted invocation too.
  const double own_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - resumed_at).count();
  EXPECT_GT(second.wall_s, own_s + 0.5 * first.wall_s);
  EXPECT_FALSE(second.interrupted);
  EXPECT_TRUE(same_bits(second.final_id, a.final_id));
  EXPECT_TRUE(same_bits(second.final_position, a.final_position));
  EXPECT_TRUE(same_bits(second.final_velocity, a.final_velocity));
  EXPECT_TRUE(same_bits(second.run.series.torque_z_Nm, a.run.series.torque_z_Nm));
  EXPECT_EQ(second.settled.height_m, a.settled.height_m);
  // The deepest contact of the stirred run travels with the checkpoint too
  // (it is of the whole run, the part before the checkpoint included).
  std::printf("largest overlap: %.4g of the smallest radius (%.4g before the checkpoint)\n", a.largest_overlap_m / a.smallest_radius_m,
              first.largest_overlap_m / a.smallest_radius_m);
  EXPECT_EQ(second.largest_overlap_m, a.largest_overlap_m);
  EXPECT_GT(a.largest_overlap_m, 0.0);
  // The measurement sums travel with the checkpoint.
  EXPECT_TRUE(same_bits(second.measurement.state(), a.measurement.state()));
  ASSERT_EQ(second.systems.size(), a.systems.size());
  for (std::size_t k = 0; k < a.systems.size(); ++k)
    EXPECT_EQ(second.systems[k].W_one_revolution_percent, a.systems[k].W_one_revolution_percent);
  // Snapshots taken before the checkpoint come back with it.
  ASSERT_EQ(second.snapshots.size(), a.snapshots.size());
  for (std::size_t k = 0; k < a.snapshots.size(); ++k) {
    EXPECT_TRUE(same_bits(second.snapshots[k].position, a.snapshots[k].position));
    EXPECT_EQ(std::memcmp(second.snapshots[k].contact_stress.data(), a.snapshots[k].contact_stress.data(),
                          a.snapshots[k].contact_stress.size() * sizeof(Mat3<double>)),
              0);
  }
}

// One expensive run a, checked in parts (each helper's ASSERTs end the test
// as they did inline: ASSERT_NO_FATAL_FAILURE).
#ifdef MIXSTRESS_READ_RUN_PY
// The data path to Python (scripts/examples/read_run.py, h5py): the script
// prints the W table and recomputes one system's W(I=1) from the stored
// interval tables with the method's formula; both agree with the C++ to
// 1e-12.
void expect_python_reads(const BedConfig& c, const BedResult& a) {
  const std::size_t k = 4;  // theta_sec 25 deg, n_d 3
  ASSERT_GT(a.systems.size(), k);
  const std::string cmd = std::string(MIXSTRESS_PYTHON3) + " " + MIXSTRESS_READ_RUN_PY + " " + c.output + " --system 4 2>&1";
  std::FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  ASSERT_EQ(pclose(p), 0) << cmd << "\n" << out;
  const std::size_t at = out.find("W(I=1) recomputed ");
  ASSERT_NE(at, std::string::npos) << out;
  const double recomputed = std::stod(out.substr(at + 18));
  const std::size_t st = out.find("stored ", at);
  ASSERT_NE(st, std::string::npos) << out;
  const double stored = std::stod(out.substr(st + 7));
  const double w = a.systems[k].W_one_revolution_percent;
  ASSERT_GT(w, 0);
  EXPECT_EQ(stored, w);
  EXPECT_NEAR(recomputed, w, 1e-12 * w) << out;
  // The table's row of the same system (5 significant digits).
  EXPECT_NE(out.find(fmt::format("{:12.5g}", w)), std::string::npos) << out;
}
#endif

TEST(AgitatedBed, RunFileReusedBedAndRestart) {
  omp_set_num_threads(1);  // one thread: robust when ctest runs other tests beside it (thread counts: test_determinism)
  const fs::path dir = scratch_dir("bed");
  const BedConfig c = small_bed(dir);
  BedRunControl ctl;
  const BedResult a = run_agitated_bed(c, ctl);
  EXPECT_FALSE(a.settled.reused);
  EXPECT_GT(a.particles, 1800u);
  EXPECT_LT(a.particles, 2300u);
  // The fill stops at the first particle that reaches the bed mass.
  EXPECT_GE(a.bed_mass_kg, c.bed_mass_kg);
  EXPECT_LT(a.bed_mass_kg, c.bed_mass_kg + 1300 * M_PI / 6 * std::pow(c.sizes.d_max(), 3));
  EXPECT_GT(a.settled.height_m, 0.01);
  EXPECT_LT(a.settled.height_m, 0.03);
  EXPECT_GT(a.settled.solid_fraction, 0.4);
  EXPECT_LT(a.settled.solid_fraction, 0.7);
  ASSERT_GE(a.snapshots.size(), 2u);
  ASSERT_NO_FATAL_FAILURE(expect_run_file(c, a, dir));
  ASSERT_NO_FATAL_FAILURE(expect_sweep_reads(c, a, dir));
#ifdef MIXSTRESS_READ_RUN_PY
  ASSERT_NO_FATAL_FAILURE(expect_python_reads(c, a));
#endif
  // The sampled intervals are those the impeller turned through while measuring.
  EXPECT_GE(a.systems[0].sampled_intervals, 1);
  EXPECT_LE(a.systems[0].sampled_intervals, int(c.revolutions * 72) + 2);
  expect_settled_bed_reused(c, a, ctl);
  expect_partial_settling_continues(c, a, dir);
  ASSERT_NO_FATAL_FAILURE(expect_bitwise_resume(c, a, dir));
  fs::remove_all(dir);
}

// A saved settled bed that is not the bed that was settled any more (a
// particle moved 5 cm up) is not reused: it is settled anew, with a warning.
TEST(AgitatedBed, TamperedSettledBedIsSettledAnew) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("bed_tampered");
  BedConfig c = small_bed(dir);
  c.seed = 7;
  c.revolutions = 0.005;
  BedRunControl ctl;
  const BedResult a = run_agitated_bed(c, ctl);
  ASSERT_FALSE(a.settled.reused);
  EXPECT_TRUE(a.warnings.empty() || a.warnings[0].find("settled bed") == std::string::npos);
  {
    // As an HDF5 tool would edit it: the data changed, the checksums valid,
    // the digest of the positions the one written when it was settled.
    BedSim sim(3);
    build_bed_scene(sim, c);
    std::uint64_t digest = 0;
    load_state(sim, a.settled.file, settled_bed_key(c),
               [&](const h5::File& f) { digest = f.read_scalar<std::uint64_t>("settled/position_digest"); });
    sim.particles.position[0].z += 0.05;
    save_state(sim, a.settled.file, settled_bed_key(c), [&](h5::File& f) {
      f.group("settled");
      f.write_scalar<std::uint64_t>("settled/position_digest", digest);
    });
  }
  const BedResult b = run_agitated_bed(c, ctl);
  EXPECT_FALSE(b.settled.reused);
  ASSERT_FALSE(b.warnings.empty());
  EXPECT_NE(b.warnings[0].find("is not a settled bed (its particle positions were changed after it was settled)"), std::string::npos)
      << b.warnings[0];
  EXPECT_NE(b.warnings[0].find("settling anew"), std::string::npos) << b.warnings[0];
  EXPECT_EQ(b.settled.solid_fraction, a.settled.solid_fraction);  // the same bed as before, settled again from the fill
  // A cache with bytes flipped in its middle fails its checksums: settled anew.
  flip_middle(b.settled.file, 256);
  const BedResult d = run_agitated_bed(c, ctl);
  EXPECT_FALSE(d.settled.reused);
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_NE(d.warnings[0].find("fails its checksum"), std::string::npos) << d.warnings[0];
  EXPECT_EQ(d.settled.solid_fraction, a.settled.solid_fraction);
}

// The warnings before a run: at the reference defaults the flat blade's tip
// gap (47 - 42.03 mm = 4.97 mm) lies between two of the smallest and two of
// the largest diameters (4.74-7.26 mm), where two particles wedge; the
// retreat blade is clear; friction from 0.8 locks spheres under the blades.
TEST(AgitatedBed, SceneWarningsCoverTheFlatBladeWedgeAndHighFriction) {
  BedConfig c;
  EXPECT_TRUE(scene_warnings(c).empty());
  c.blade = "flat";
  const auto flat = scene_warnings(c);
  ASSERT_EQ(flat.size(), 1u);
  EXPECT_NE(flat[0].find("flat-blade tip-vessel wall clearance 4.97 mm lies in [2 d_min, 2 d_max] = [4.74, 7.26] mm"), std::string::npos)
      << flat[0];
  c.blade = "retreat";
  c.contacts.sliding_friction = 0.79;
  EXPECT_TRUE(scene_warnings(c).empty());
  c.contacts.sliding_friction = 1;
  ASSERT_EQ(scene_warnings(c).size(), 1u);
  EXPECT_NE(scene_warnings(c)[0].find("contact.sliding_friction = 1"), std::string::npos);
}

std::string scene_error(const std::string& text) {
  const fs::path dir = scratch_dir("scene");
  const fs::path p = dir / "scene.toml";
  std::ofstream(p) << text;
  BedConfig c;
  try {
    apply_scene_file(p.string(), c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(AgitatedBed, BadSceneFilesAreRefusedByName) {
  EXPECT_NE(scene_error("[impeller]\nrpmm = 78\n").find("unknown key impeller.rpmm"), std::string::npos);
  EXPECT_NE(scene_error("[impeller]\nrpm = -3\n").find("impeller.rpm = -3 rev/min is out of range (0, 2000] rev/min"), std::string::npos);
  EXPECT_NE(scene_error("[bed]\nmass_kg = \"heavy\"\n").find("bed.mass_kg must be a number in kg"), std::string::npos);
  EXPECT_NE(scene_error("[impeller]\nblade = \"curly\"\n").find("must be \"retreat\" or \"flat\""), std::string::npos);
  EXPECT_NE(scene_error("[bed\nmass_kg = 1\n").find("scene.toml"), std::string::npos);
  // A good file applies, with units converted.
  const fs::path dir = scratch_dir("scene_ok");
  std::ofstream(dir / "ok.toml") << "[bed]\nmedian_diameter_mm = 2\n[impeller]\nrpm = 60\n";
  BedConfig c;
  apply_scene_file((dir / "ok.toml").string(), c);
  EXPECT_DOUBLE_EQ(c.sizes.median_diameter_m, 0.002);
  EXPECT_DOUBLE_EQ(c.geometry.rpm, 60);
}

}  // namespace
}  // namespace mixstress::testing
