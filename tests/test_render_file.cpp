// A small synthetic run file in the layout of host/run_file.hpp plus
// /measurement is read back and every picture type is drawn from it; bad
// inputs are refused with a message naming the value and leave no PNG.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include "host/png_tag.hpp"
#include "host/bed_config.hpp"
#include "host/bed_run.hpp"
#include "host/measurement_file.hpp"
#include "host/hdf5_file.hpp"
#include "render/offscreen_window.hpp"
#include "render/html_page.hpp"
#include "render/pictures.hpp"
#include "render/run_report.hpp"
#include "render/synthetic_bed.hpp"
#include "png_check.hpp"
#include "scratch_dir.hpp"

using namespace mixstress;
using namespace mixstress::render;
using mixstress::testing::scratch_dir;
namespace fs = std::filesystem;

namespace {
const bool display_unset = [] { return unsetenv("DISPLAY") == 0; }();

constexpr int kSnapshots = 3, kSystems = 2, kDivisions = 3, kIntervals = 8, kParticles = 600;

// Writes the run file; particles' contact stress is a pressure p = 100 z/mm Pa.
void write_run(const std::string& path) {
  h5::File f = h5::File::create(path);
  f.group("config");
  BedConfig c;
  for (const auto& p : bed_params()) f.write_scalar<double>("config/" + p.section + "." + p.key, p.ref(c) / p.scale);
  f.write_string("config/impeller.blade", "retreat");
  f.group("snapshots");
  const SyntheticBed bed = synthetic_bed(c.geometry, kParticles, 0.0015);
  const std::size_t n = bed.radius_m.size();
  for (int k = 0; k < kSnapshots; ++k) {
    const std::string g = fmt::format("snapshots/{:05d}", k);
    f.group(g);
    f.write_scalar<double>(g + "/time_s", 1.0 + 0.2 * k);
    f.write_scalar<double>(g + "/revolution", 2.0 + 0.25 * k);
    f.write_scalar<double>(g + "/impeller_angle_rad", 0.5 * M_PI * k);
    std::vector<double> vel(3 * n, 0.01), stress(9 * n, 0);
    std::vector<std::int32_t> id(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double r = bed.radius_m[i], V = 4.0 / 3.0 * M_PI * r * r * r, p = 100 * bed.position_m[3 * i + 2] * 1e3;
      stress[9 * i + 0] = -p * V;  // uniaxial: sqrt(J2) = p / sqrt(3)
      id[i] = std::int32_t(i);
    }
    f.write(g + "/position_m", bed.position_m.data(), n, 3);
    f.write(g + "/velocity_m_s", vel.data(), n, 3);
    f.write(g + "/angular_velocity_rad_s", vel.data(), n, 3);
    f.write(g + "/radius_m", bed.radius_m);
    f.write(g + "/id", id);
    f.write(g + "/contact_stress_Nm", stress.data(), n, 9);
  }
  f.group("timeseries");
  std::vector<double> t, rev, tz, pw, ke, con, ph;
  for (int i = 0; i < 200; ++i) {
    t.push_back(i * 0.01);
    rev.push_back(i * 0.01 * 78 / 60);
    tz.push_back(-0.1 - 0.02 * std::sin(i * 0.2));
    pw.push_back(0.8);
    ke.push_back(1e-3);
    con.push_back(5000);
    ph.push_back(i < 120 ? 0 : 1);
  }
  for (auto [name, v] : {std::pair{"time_s", &t},
                         {"revolution", &rev},
                         {"impeller_torque_z_Nm", &tz},
                         {"impeller_power_W", &pw},
                         {"kinetic_energy_J", &ke},
                         {"contacts", &con},
                         {"phase", &ph}})
    f.write(std::string("timeseries/") + name, *v);
  const int nd = kDivisions, nc = nd * nd;
  std::vector<SystemResult> systems(kSystems);
  for (int s = 0; s < kSystems; ++s) {
    SystemResult& m = systems[s];
    m.system = {10.0 * (s + 1), 45.0, nd, 0.04, 0.03};
    m.intervals = kIntervals;  // 45 deg each
    m.W_one_revolution_percent = 1.5 + s;
    m.particles_per_cell_mean = 20.0 * (s + 1);
    for (int k = 0; k < nc; ++k) {
      m.cell_tau_D_Pa.push_back(50.0 * (k + 1));
      m.cell_sqrt_J2_Pa.push_back(60.0 * (k + 1));
      m.cell_strain_per_rev.push_back(0.01 * (k + 1));
      m.cell_particles_mean.push_back(k == nc - 1 ? 0 : 10);  // the top outer cell is empty
    }
    for (auto* v : {&m.tau_D_Pa, &m.sqrt_J2_Pa, &m.v_theta_m_s, &m.strain_rate_1_s, &m.strain, &m.mass_fraction, &m.particles})
      v->assign(kIntervals * nc, 0.0);
    m.empty.assign(kIntervals * nc, 0);
    for (int i = 0; i < kIntervals; ++i) {
      m.theta_imp_deg.push_back(22.5 + 45 * i);
      for (int k = 0; k < nc; ++k) {
        m.tau_D_Pa[i * nc + k] = m.cell_tau_D_Pa[k] * (1 + 0.5 * std::cos(m.theta_imp_deg.back() * M_PI / 180));
        m.strain[i * nc + k] = m.cell_strain_per_rev[k] / kIntervals;
        m.mass_fraction[i * nc + k] = 1.0 / nc;
        m.empty[i * nc + k] = k == nc - 1;
      }
    }
  }
  write_measurement(f, systems, AttritionLaw{});
  f.commit();
}

struct RenderFile : ::testing::Test {
  fs::path dir, run;
  PictureSettings s;
  void SetUp() override {
    dir = scratch_dir("render_file");
    run = dir / "run.h5";
    write_run(run.string());
    s.width_px = 640;
    s.height_px = 480;
  }
  void expect_png(const fs::path& p, int w, int h) { mixstress::testing::expect_png(p, w, h); }
  template <class F>
  int count_pixels(const fs::path& p, F&& f) {
    return mixstress::testing::count_pixels(p, f);
  }
  std::string expect_input_error(const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no InputError";
    return "";
  }
};
}  // namespace

TEST_F(RenderFile, ReadsTheLayout) {
  EXPECT_TRUE(display_unset);
  const RunData r(run.string());
  EXPECT_EQ(r.snapshot_count(), std::size_t(kSnapshots));
  EXPECT_DOUBLE_EQ(r.geometry().vessel_radius_m, 0.047);
  const ParticleFrame f = r.snapshot(2);
  EXPECT_DOUBLE_EQ(f.impeller_angle_rad, M_PI);
  ASSERT_EQ(f.size(), std::size_t(kParticles));
  const auto v = frame_values(f, Measure::sqrt_j2);
  EXPECT_NEAR(v[0], 100 * f.position_m[2] * 1e3 / std::sqrt(3.0), 1e-6 * v[0]);
  const auto ms = r.measurement();
  ASSERT_EQ(ms.size(), std::size_t(kSystems));
  EXPECT_EQ(ms[1].system.divisions, kDivisions);
  EXPECT_EQ(ms[1].intervals, kIntervals);
  EXPECT_DOUBLE_EQ(ms[1].particles_per_cell_mean, 40);
  EXPECT_DOUBLE_EQ(ms[1].system.sector_deg, 20);
  EXPECT_DOUBLE_EQ(ms[1].cell_tau_D_Pa[2], 150);
  EXPECT_DOUBLE_EQ(ms[1].tau_D_Pa[kDivisions * kDivisions], 50 * (1 + 0.5 * std::cos(67.5 * M_PI / 180)));
  EXPECT_EQ(ms[0].empty[kDivisions * kDivisions - 1], 1);
}

TEST_F(RenderFile, EveryPictureType) {
  const RunData r(run.string());
  for (auto cam : {CameraPreset::oblique, CameraPreset::top, CameraPreset::side}) {
    const fs::path p = dir / ("mixer_" + camera_name(cam) + ".png");
    mixer_picture(r, 1, cam, cam == CameraPreset::side, s, p.string());
    expect_png(p, 640, 480);
  }
  PictureSettings vm = s;
  vm.measure = Measure::von_mises;
  mixer_picture(r, 0, CameraPreset::oblique, true, vm, (dir / "vm.png").string());
  expect_png(dir / "vm.png", 640, 480);
  PictureSettings lg = s;
  lg.log_colour = true;
  mixer_picture(r, 0, CameraPreset::oblique, false, lg, (dir / "log.png").string());
  expect_png(dir / "log.png", 640, 480);
  lg.range_lo = 0;
  lg.range_hi = 10;
  EXPECT_THROW(mixer_picture(r, 0, CameraPreset::oblique, false, lg, (dir / "log0.png").string()), InputError);
  EXPECT_FALSE(fs::exists(dir / "log0.png"));
  base_map_picture(r, 2, std::nan(""), std::nan(""), s, (dir / "base.png").string());
  expect_png(dir / "base.png", 640, 480);
  base_map_picture(r, 2, 0.0015, 0.001, s, (dir / "base_slice.png").string());
  expect_png(dir / "base_slice.png", 640, 480);
  const auto cells = cell_map_pictures(r, -1, s, (dir / "cells").string());
  EXPECT_EQ(cells.size(), std::size_t(2 * kSystems));
  for (const auto& c : cells) expect_png(c, 640, 480);
  torque_plot(r, s, (dir / "torque.png").string());
  expect_png(dir / "torque.png", 640, 480);
  tau_vs_angle_plot(r, 1, 5, s, (dir / "tau.png").string());
  expect_png(dir / "tau.png", 640, 480);
  w_vs_np_plot_from_run(r, s, (dir / "wnp.png").string());
  expect_png(dir / "wnp.png", 640, 480);
  // Both systems' markers are drawn (blue and red, one point each).
  EXPECT_GT(count_pixels(dir / "wnp.png", [](int red, int g, int b) { return red > 150 && g < 90 && b < 90; }), 10);
  EXPECT_GT(count_pixels(dir / "wnp.png", [](int red, int g, int b) { return b > 150 && red < 90 && g < 120; }), 10);
  {
    std::ofstream csv(dir / "sweep.csv");
    csv << "d_med_mm,sector_deg,divisions,W_I1_percent,Np_ave\n3,10,4,2.5,12\n3,20,4,1.5,40\n2,10,4,1.2,60\n";
  }
  w_vs_np_plot_from_csv((dir / "sweep.csv").string(), s, (dir / "wnp_csv.png").string());
  expect_png(dir / "wnp_csv.png", 640, 480);
  {
    std::ofstream csv(dir / "bench.csv");
    csv << "threads,steps,particles,seconds,particle_steps_per_s,speedup,efficiency\n1,100,13500,1,1e7,1,1\n2,100,13500,0.6,1.6e7,1.64,0.82\n";
  }
  thread_scaling_plot((dir / "bench.csv").string(), s, (dir / "scaling.png").string());
  expect_png(dir / "scaling.png", 640, 480);
  {
    std::ofstream csv(dir / "study.csv");
    csv << "variant,start,W_max_rel_err,wall_s_per_rev\nreference,own spin-up,0,600\ninterval_15,steady state,0.04,590\n"
           "dt_0.1,own spin-up,0.12,250\n";
  }
  pareto_plot((dir / "study.csv").string(), s, (dir / "pareto.png").string());
  expect_png(dir / "pareto.png", 640, 480);
  {
    std::ofstream csv(dir / "study_bad.csv");
    csv << "variant,start,W_max_rel_err,wall_s_per_rev\nreference,own spin-up,0,600s\n";
  }
  EXPECT_NE(expect_input_error([&] {
              pareto_plot((dir / "study_bad.csv").string(), s, (dir / "bad_pareto.png").string());
            }).find("column 'wall_s_per_rev': '600s' is not a finite number"),
            std::string::npos);
  // A revolution in 90 deg steps (4 frames), and one frame per snapshot.
  SequenceOptions so;
  so.every_deg = 90;
  const auto seq = write_sequence(r, so, s, (dir / "frames").string());
  EXPECT_EQ(seq.frames, 4u);
  for (int j = 0; j < 4; ++j) expect_png(dir / "frames" / fmt::format("frame_{:04d}.png", j), 640, 480);
  so.every_deg = 0;
  EXPECT_EQ(write_sequence(r, so, s, (dir / "frames_snap").string()).frames, std::size_t(kSnapshots));
  std::printf("sequence frame of %d particles at 640 x 480: first %.3f s, then %.3f s\n", kParticles, seq.first_frame_s, seq.mean_frame_s);
}

TEST_F(RenderFile, InMemorySnapshotAsInTheFile) {
  // A host Snapshot (a run still in memory) gives the same frame as the file.
  const RunData r(run.string());
  const ParticleFrame f = r.snapshot(1);
  mixstress::Snapshot snap;
  snap.time_s = f.time_s;
  snap.revolution = f.revolution;
  snap.impeller_angle_rad = f.impeller_angle_rad;
  for (std::size_t i = 0; i < f.size(); ++i) {
    snap.position.push_back({f.position_m[3 * i], f.position_m[3 * i + 1], f.position_m[3 * i + 2]});
    snap.velocity.push_back({f.velocity_m_s[3 * i], f.velocity_m_s[3 * i + 1], f.velocity_m_s[3 * i + 2]});
    snap.radius.push_back(f.radius_m[i]);
    Mat3<double> m{};
    for (int k = 0; k < 9; ++k) m.m[k] = f.stress_Nm[9 * i + k];
    snap.contact_stress.push_back(m);
  }
  const ParticleFrame g = frame_of(snap);
  EXPECT_EQ(g.position_m, f.position_m);
  EXPECT_EQ(g.stress_Nm, f.stress_Nm);
  mixer_picture(r.geometry(), g, 1, CameraPreset::oblique, false, s, (dir / "memory.png").string());
  mixer_picture(r, 1, CameraPreset::oblique, false, s, (dir / "file.png").string());
  expect_png(dir / "memory.png", 640, 480);
  std::ifstream a(dir / "memory.png", std::ios::binary), b(dir / "file.png", std::ios::binary);
  EXPECT_TRUE(std::equal(std::istreambuf_iterator<char>(a), {}, std::istreambuf_iterator<char>(b)));
}

TEST_F(RenderFile, DefaultSet) {
  const auto files = write_default_pictures(run.string(), (dir / "default").string(), s);
  // 4 mixer views, base layer, torque, 2 x 2 cell maps, tau_D vs angle, W vs N_p, W vs revolutions.
  EXPECT_EQ(files.size(), 13u);
  for (const auto& f : files) expect_png(f, 640, 480);
  EXPECT_TRUE(write_default_pictures_or_warn(run.string(), (dir / "default2").string()));
  EXPECT_FALSE(write_default_pictures_or_warn((dir / "missing.h5").string(), (dir / "default3").string()));
  // Once a signal has set the stop flag, the next picture is not begun: the
  // set stops with Interrupted (not a failure to warn of), no .part left.
  std::atomic<int> stop{1};
  set_stop_flag(&stop);
  EXPECT_THROW(write_default_pictures_or_warn(run.string(), (dir / "stopped").string()), Interrupted);
  set_stop_flag(nullptr);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "stopped"), fs::directory_iterator()), 0);
  // Every picture says it is ours (the check that a PNG in the way is not someone else's).
  for (const auto& f : files) EXPECT_TRUE(png_is_ours(f)) << f;
}

// The run's report page: the answer of the headline system, the systems'
// table, and every picture linked relative to the page, found where the
// link says; no scripts or outside links. Without pictures, still a page.
TEST_F(RenderFile, ReportLinksThePicturesAndGivesTheAnswer) {
  const fs::path pictures = dir / "run_pictures";
  const auto drawn = write_default_pictures(run.string(), pictures.string(), s);
  std::ofstream(pictures / "tau_D_vs_angle_theta10_nd3_cell_1.png") << "an earlier run's picture";  // not this run's: not linked
  const std::string page_path = default_report_path(run.string());
  EXPECT_EQ(fs::path(page_path), dir / "run_report.html");
  write_run_report(run.string(), drawn, page_path);
  EXPECT_FALSE(fs::exists(page_path + ".part"));
  std::ifstream in(page_path);
  const std::string page((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(page.rfind(kHtmlPageHead, 0), 0u);
  // Headline: the system nearest theta_sec 25 deg, n_d 3 (here 20 deg, W 2.5 %).
  EXPECT_NE(page.find("W(I=1) = 2.5 % of the bed mass per revolution at theta_sec = 20 deg, n_d = 3"), std::string::npos) << page;
  EXPECT_NE(page.find("<td>theta_sec = 10 deg, n_d = 3</td><td>20</td><td>1.5</td>"), std::string::npos);
  int images = 0;
  for (std::size_t at = page.find("<img src=\""); at != std::string::npos; at = page.find("<img src=\"", at + 1), ++images) {
    const std::size_t from = at + 10, to = page.find('"', from);
    const std::string src = page.substr(from, to - from);
    EXPECT_EQ(src.rfind("run_pictures/", 0), 0u) << src;
    EXPECT_TRUE(fs::exists(dir / src)) << src;
  }
  EXPECT_EQ(images, 13);  // the standard set, each once
  // Every input of the run, by its scene-file key, with its unit.
  const BedConfig cfg = RunData(run.string()).config();
  for (const auto& p : bed_params())
    if (applies(p, cfg)) {
      EXPECT_NE(page.find("<td>" + p.section + "." + p.key + "</td>"), std::string::npos) << p.key;
    }
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_EQ(page.find("http"), std::string::npos);
  EXPECT_EQ(page.find("theta10_nd3_cell_1"), std::string::npos);
  write_run_report(run.string(), {}, (dir / "bare.html").string());
  std::ifstream bare(dir / "bare.html");
  const std::string b((std::istreambuf_iterator<char>(bare)), {});
  EXPECT_NE(b.find("No pictures were found"), std::string::npos);
  EXPECT_EQ(b.find("<img"), std::string::npos);
}

TEST_F(RenderFile, BadInputsNameTheValueAndLeaveNoPicture) {
  const RunData r(run.string());
  const fs::path p = dir / "bad.png";
  EXPECT_NE(
      expect_input_error([&] { mixer_picture(r, 7, CameraPreset::oblique, false, s, p.string()); }).find("snapshot 7 out of range [0, 2]"),
      std::string::npos);
  EXPECT_NE(expect_input_error([&] { RunData((dir / "nope.h5").string()); }).find("nope.h5"), std::string::npos);
  EXPECT_NE(expect_input_error([&] { parse_measure("stress"); }).find("'stress'"), std::string::npos);
  EXPECT_NE(expect_input_error([&] { parse_camera("front"); }).find("'front'"), std::string::npos);
  EXPECT_NE(expect_input_error([&] { tau_vs_angle_plot(r, 0, 10, s, p.string()); }).find("cell 10 out of range [1, 9]"), std::string::npos);
  EXPECT_NE(expect_input_error([&] { tau_vs_angle_plot(r, 0, 9, s, p.string()); }).find("empty in every interval"), std::string::npos);
  EXPECT_NE(expect_input_error([&] { cell_map_pictures(r, 5, s, dir.string()); }).find("measurement system 5 out of range [0, 1]"),
            std::string::npos);
  EXPECT_NE(expect_input_error([&] { base_map_picture(r, 0, 0.5, 0.001, s, p.string()); }).find("no particle centre in the slice"),
            std::string::npos);
  EXPECT_NE(expect_input_error([&] { thread_scaling_plot((dir / "none.csv").string(), s, p.string()); }).find("none.csv"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(p));
  EXPECT_FALSE(fs::exists(p.string() + ".part"));
}

#ifdef MIXSTRESS_RENDER_RUN
// The binary: a bad value gives a message naming it, a non-zero exit and no
// PNG; a good call writes the picture.
TEST_F(RenderFile, RenderRunBinary) {
  const fs::path out = dir / "cli", err = dir / "err.txt";
  auto run_cli = [&](const std::string& args) {
    const std::string cmd = std::string("env -u DISPLAY ") + MIXSTRESS_RENDER_RUN + " " + args + " --out " + out.string() +
                            (args.find("--size") == std::string::npos ? " --size 320x240" : "") + " > " + (dir / "out.txt").string() +
                            " 2> " + err.string();
    const int rc = std::system(cmd.c_str());
    std::ifstream in(err);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return std::pair{rc, text};
  };
  auto pngs = [&] {
    int n = 0;
    if (fs::exists(out))
      for (const auto& e : fs::recursive_directory_iterator(out)) n += e.path().extension() == ".png" || e.path().extension() == ".part";
    return n;
  };
  for (auto [args, says] : {std::pair{run.string() + " --picture mixer --snapshot 7", "snapshot 7 out of range [0, 2]"},
                            {run.string() + " --picture mixer --measure tresca", "'tresca'"},
                            {(dir / "missing.h5").string(), "missing.h5"},
                            {run.string() + " --picture cells --system 4", "measurement system 4 out of range"},
                            {run.string() + " --picture fancy", "'fancy'"},
                            {run.string() + " --picture mixer --size 10x10", "10 x 10"}}) {
    const auto [rc, text] = run_cli(args);
    EXPECT_NE(rc, 0) << args;
    EXPECT_NE(text.find(says), std::string::npos) << args << " printed: " << text;
    EXPECT_EQ(pngs(), 0) << args;
  }
  const auto [rc, text] = run_cli(run.string() + " --picture mixer --picture tau-angle --snapshot 1 --camera top --cutaway");
  EXPECT_EQ(rc, 0) << text;
  EXPECT_EQ(pngs(), 2);
}
#endif
