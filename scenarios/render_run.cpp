// render_run: redraws the pictures of a finished agitated-bed run from its
// HDF5 file (no re-simulation), off-screen (no X server, DISPLAY may be
// unset); --benchmark times a synthetic 100,000-particle mixer view.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "host/command_line.hpp"
#include "host/output_check.hpp"
#include "render/offscreen_window.hpp"
#include "render/html_page.hpp"
#include "render/csv_table.hpp"
#include "render/pictures.hpp"
#include "render/run_report.hpp"
#include "render/style.hpp"
#include "render/synthetic_bed.hpp"

using namespace mixstress;
using namespace mixstress::render;
namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Synthetic bed of n spheres (stress rising with height and angle), timed:
// the first view (context, shaders, upload), then `frames` frames of a
// rotating impeller with new particle data each frame, as in a sequence.
int benchmark(std::size_t n, int frames, const PictureSettings& s, const std::string& dir) {
  const MixerGeometry g = MixerGeometry::reference();
  // Radius so that n spheres fill the vessel to about 1.3 vessel radii.
  const double vol = M_PI * g.vessel_radius_m * g.vessel_radius_m * 1.3 * g.vessel_radius_m * 0.55;
  // (A few spheres would be larger than the annulus: at most 0.4 of its width.)
  const double r = std::min(std::cbrt(vol / double(n) * 3 / (4 * M_PI)), 0.4 * (g.vessel_radius_m - g.inner_radius_m()));
  const SyntheticBed bed = synthetic_bed(g, n, r);
  std::vector<double> v(bed.radius_m.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = 1000 * bed.position_m[3 * i + 2] / g.vessel_radius_m *
           (1.5 + std::sin(std::atan2(bed.position_m[3 * i + 1], bed.position_m[3 * i])));
  fs::create_directories(dir);
  MixerViewOptions o;
  o.width_px = s.width_px;
  o.height_px = s.height_px;
  o.point_gaussian = s.point_gaussian;
  o.cull_hidden = s.cull_hidden;
  o.label_format = auto_label_format(0, 3000);
  auto t0 = std::chrono::steady_clock::now();
  MixerView view(g, o);
  view.set_particles(bed.position_m, bed.radius_m, v);
  view.set_range(0, 3000);
  view.set_title(fmt::format("render benchmark: {} synthetic particles", v.size()));
  view.write_png((fs::path(dir) / "bench_view.png").string());
  const double first_s = seconds_since(t0);
  const OffscreenWindow& w = view.window();
  std::printf("mapper: %s; image %d x %d px; particles %zu (radius %.2f mm)\n",
              s.point_gaussian ? "vtkPointGaussianMapper" : "vtkOpenGLSphereMapper", s.width_px, s.height_px, v.size(), r * 1e3);
  std::printf("spheres drawn after occlusion culling: %zu of %zu\n", view.particles_drawn(), v.size());
  std::printf("first view: %.3f s (draw %.3f s, read-back %.3f s, PNG %.3f s; rest: context, scene, upload)\n", first_s, w.last_render_s,
              w.last_readback_s, w.last_png_s);
  double sum = 0, draw = 0, png = 0;
  for (int f = 0; f < frames; ++f) {
    t0 = std::chrono::steady_clock::now();
    view.set_particles(bed.position_m, bed.radius_m, v);
    view.set_impeller_angle_rad(f * 5 * M_PI / 180);
    view.write_png((fs::path(dir) / fmt::format("bench_frame_{:04d}.png", f)).string());
    const double dt = seconds_since(t0);
    sum += dt;
    draw += w.last_render_s;
    png += w.last_readback_s + w.last_png_s;
  }
  if (frames > 0)
    std::printf("sequence frame (new particle data, new angle, PNG): %.3f s mean over %d frames (draw %.3f s, read-back + PNG %.3f s)\n",
                sum / frames, frames, draw / frames, png / frames);
  std::printf("view of %zu particles: %.3f s first, %.3f s per further view\n", v.size(), first_s, frames > 0 ? sum / frames : first_s);
  return 0;
}

// The command line, as parsed (NaN and -1: the documented defaults).
struct Options {
  std::string run_path, out, measure = "sqrt_j2", camera = "oblique", mapper = "sphere", size = "1600x1200", sweep_csv, bench_csv,
                             study_csv;
  std::vector<std::string> pictures;
  long snapshot = -1;
  int system = -1, cell = 0, frames = 10;
  double range_lo = std::nan(""), range_hi = std::nan(""), slice_z_mm = std::nan(""), slice_mm = std::nan(""), every_deg = 5;
  bool cutaway = false, bench = false, log_colour = false, no_cull = false, report = false, overwrite = false;
  std::size_t bench_particles = 100000;
};

void add_options(CLI::App& app, Options& o) {
  app.add_option("run", o.run_path, "run file (HDF5) written by agitated_bed");
  app.add_option(
      "--picture", o.pictures,
      "picture(s) to draw (repeatable): mixer, base, cells, torque, tau-angle, w-np, scaling, pareto, sequence, all [default: all = "
      "the standard set]");
  add_number(app, "--snapshot", o.snapshot, "snapshot index 0.. for mixer and base [default: the last]",
             NumberRule{0, 1e9, true, false, ""});
  app.add_option("--measure", o.measure, "particle colour: sqrt_j2 [Pa], von_mises [Pa], pressure [Pa] or speed [m/s] [default: sqrt_j2]");
  app.add_option("--camera", o.camera, "camera of the mixer view and sequence: oblique, top or side [default: oblique]");
  app.add_flag("--cutaway", o.cutaway, "cut away the front half (y < 0) of the vessel and bed");
  app.add_option("--size", o.size, "image size WIDTHxHEIGHT in pixels [default: 1600x1200]");
  const NumberRule finite{-HUGE_VAL, HUGE_VAL, false, false, ""};
  add_number(app, "--range-lo", o.range_lo, "colour range low end, in the unit of --measure [default: 1st percentile]", finite);
  add_number(app, "--range-hi", o.range_hi, "colour range high end, in the unit of --measure [default: 99th percentile]", finite);
  app.add_flag("--log-colour", o.log_colour, "logarithmic colour scale for the particles (stresses are heavy-tailed)");
  add_number(app, "--slice-z-mm", o.slice_z_mm,
             "base map: height of the slice centre [mm] [default: the lowest layer, centres below d_med]",
             NumberRule{0, 1e4, false, false, "mm"});
  add_number(app, "--slice-thickness-mm", o.slice_mm, "base map: slice thickness [mm] [default: d_med]",
             NumberRule{0, 1e4, false, true, "mm"});
  add_number(app, "--system", o.system, "measurement system 0.. for cells (default: all) and tau-angle (default: 0)",
             NumberRule{0, 1e4, true, false, ""});
  add_number(app, "--cell", o.cell, "cell number 1..n_d^2 (as on the cell maps) for tau-angle [default: highest tau_D]",
             NumberRule{1, 400, true, false, ""});
  app.add_option("--sweep-csv", o.sweep_csv,
                 "w-np: sweep CSV (d_med_mm,sector_deg,divisions,W_I1_percent,Np_ave) instead of the run's systems");
  app.add_option("--study-csv", o.study_csv, "pareto: the trade study's table (agitated_bed --study) [default: study/study.csv]");
  app.add_option("--bench-csv", o.bench_csv, "scaling: thread-scaling CSV written by bench_mixer [default: bench_mixer.csv]");
  add_number(app, "--every-deg", o.every_deg,
             "sequence: one revolution of the impeller in steps of this many degrees, particles from the nearest snapshot; 0: one "
             "frame per snapshot, in order [default: 5]",
             NumberRule{0, 360, false, false, "deg"});
  app.add_option("--mapper", o.mapper,
                 "particle drawing: sphere (vtkOpenGLSphereMapper impostors) or gaussian (vtkPointGaussianMapper) [default: sphere]");
  app.add_flag("--no-cull", o.no_cull, "draw every sphere, also those hidden behind others (same picture, slower; for comparison)");
  app.add_flag("--report", o.report,
               "draw the standard set and write the run's report page, <stem>_report.html beside the run file (links the pictures)");
  app.add_flag("--overwrite", o.overwrite, "with --report: replace a file at <stem>_report.html that this program did not write");
  app.add_flag("--benchmark", o.bench, "time a synthetic mixer view and sequence frames (no run file needed)");
  add_number(app, "--particles", o.bench_particles, "benchmark: particle count [default: 100000]", NumberRule{1, 1e7, true, false, ""});
  add_number(app, "--frames", o.frames, "benchmark: sequence frames timed after the first view [default: 10]",
             NumberRule{0, 1e4, true, false, ""});
  app.add_option("--out", o.out, "folder of the pictures [default: <run file stem>_pictures]")->check(non_empty_path());
}

// A flag's unknown word is a usage error, like a bad number.
template <class Parse>
auto as_usage_error(Parse&& parse) {
  try {
    return parse();
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
}

PictureSettings picture_settings(const Options& o) {
  PictureSettings s;
  s.measure = as_usage_error([&] { return parse_measure(o.measure); });
  char tail = 0;
  if (std::sscanf(o.size.c_str(), "%dx%d%c", &s.width_px, &s.height_px, &tail) != 2)  // (the window checks the range)
    throw UsageError("--size '" + o.size + "' is not WIDTHxHEIGHT (e.g. 1600x1200)");
  if (o.mapper != "sphere" && o.mapper != "gaussian") throw UsageError("--mapper '" + o.mapper + "' unknown (choose sphere or gaussian)");
  s.point_gaussian = o.mapper == "gaussian";
  s.range_lo = o.range_lo;
  s.range_hi = o.range_hi;
  s.log_colour = o.log_colour;
  s.cull_hidden = !o.no_cull;
  return s;
}

// Draws one picture p of the chosen list; returns the file(s) written.
std::string draw_picture(const std::string& p, const Options& o, const RunData* run, std::size_t snap, CameraPreset cam,
                         const PictureSettings& s) {
  auto file = [&](const std::string& n) { return (fs::path(o.out) / n).string(); };
  std::string what;
  if (p == "mixer") {
    what = file(fmt::format("mixer_{}{}_{:05d}.png", camera_name(cam), o.cutaway ? "_cutaway" : "", snap));
    mixer_picture(*run, snap, cam, o.cutaway, s, what);
  } else if (p == "base") {
    what = file(fmt::format("base_layer_{:05d}.png", snap));
    base_map_picture(*run, snap, o.slice_z_mm * 1e-3, o.slice_mm * 1e-3, s, what);
  } else if (p == "cells") {
    for (const auto& f : cell_map_pictures(*run, o.system, s, o.out)) what += (what.empty() ? "" : "\n") + f;
  } else if (p == "torque") {
    what = file("torque.png");
    torque_plot(*run, s, what);
  } else if (p == "tau-angle") {
    const int sys = o.system < 0 ? 0 : o.system;
    int c = o.cell;
    const auto ms = run->measurement();
    const bool known = std::size_t(sys) < ms.size();  // else the plot names the problem
    if (c == 0) c = known ? hottest_cell(ms[std::size_t(sys)]) : 1;
    what = file(fmt::format("tau_D_vs_angle_{}_cell_{}.png", known ? system_label(ms[std::size_t(sys)].system) : "system", c));
    tau_vs_angle_plot(*run, sys, c, s, what);
  } else if (p == "pareto") {
    what = file("study_pareto.png");
    pareto_plot(o.study_csv.empty() ? "study/study.csv" : o.study_csv, s, what);
  } else if (p == "w-np") {
    what = file("W_vs_Np.png");
    if (!o.sweep_csv.empty()) w_vs_np_plot_from_csv(o.sweep_csv, s, what);
    else w_vs_np_plot_from_run(*run, s, what);
  } else if (p == "scaling") {
    what = file("thread_scaling.png");
    thread_scaling_plot(o.bench_csv.empty() ? "bench_mixer.csv" : o.bench_csv, s, what);
  } else if (p == "sequence") {
    SequenceOptions so;
    so.every_deg = o.every_deg;
    so.camera = cam;
    so.cutaway = o.cutaway;
    const auto r = write_sequence(*run, so, s, (fs::path(o.out) / "frames").string());
    what = fmt::format("{} ({} frames; first {:.2f} s, then {:.2f} s per frame)", r.pattern, r.frames, r.first_frame_s, r.mean_frame_s);
  }
  return what;
}

// Every check before the picture folder is made (a refused call leaves
// nothing), then the pictures. Throws on a bad input.
int render_pictures(Options& o) {
  check_gl_binding();
  const PictureSettings s = picture_settings(o);
  const CameraPreset cam = as_usage_error([&] { return parse_camera(o.camera); });
  if (o.bench && o.report) throw UsageError("--report and --benchmark: the benchmark draws no run, so there is no page to write");
  if (o.bench) {
    const std::string dir = o.out.empty() ? "render_benchmark" : o.out;
    check_picture_folder("--out", dir);
    return benchmark(o.bench_particles, o.frames, s, dir);
  }
  if (o.every_deg > 0 && o.every_deg < 0.1)
    throw UsageError(fmt::format("--every-deg = {:g} deg: {:.0f} frames a revolution; at least 0.1 deg (3,600 frames), or 0", o.every_deg,
                                 360 / o.every_deg));
  const auto& pictures = o.pictures;
  const bool only_scaling = pictures.size() == 1 && (pictures[0] == "scaling" || pictures[0] == "pareto");  // (no run file needed)
  if (o.run_path.empty() && !only_scaling) throw InputError("no run file given (render_run RUN.h5 ...; see --help)");
  const bool default_set = pictures.empty() || (pictures.size() == 1 && pictures[0] == "all");
  if (!default_set)
    for (const auto& p : pictures)
      if (p != "mixer" && p != "base" && p != "cells" && p != "torque" && p != "tau-angle" && p != "w-np" && p != "scaling" &&
          p != "pareto" && p != "sequence")
        throw UsageError("--picture: unknown picture '" + p +
                         "' (choose mixer, base, cells, torque, tau-angle, w-np, scaling, pareto, sequence or all)");
  if (!o.run_path.empty() && !fs::is_regular_file(o.run_path)) throw InputError("file not found: " + o.run_path);
  if (o.report && !default_set) throw UsageError("--report draws the standard set: give no --picture with it (or --picture all)");
  const std::string report = o.report ? default_report_path(o.run_path) : "";
  if (o.report)  // a page that is not ours is never replaced (unless --overwrite)
    check_output_path(
        "--report", report, [](const std::string& p) { return text_starts_with(p, kHtmlPageHead); }, o.overwrite, nullptr);
  // The inputs read before the folder is made: a refused call leaves nothing.
  if (!o.run_path.empty()) RunData probe(o.run_path);
  for (const auto& p : pictures) {
    if (p == "scaling")
      read_csv(o.bench_csv.empty() ? "bench_mixer.csv" : o.bench_csv, {"threads", "particle_steps_per_s", "speedup", "efficiency"});
    if (p == "pareto") read_csv(o.study_csv.empty() ? "study/study.csv" : o.study_csv, {"W_max_rel_err", "wall_s_per_rev"}, {"variant"});
  }
  if (o.out.empty()) o.out = o.run_path.empty() ? "pictures" : default_picture_dir(o.run_path);
  check_picture_folder("--out", o.out);
  fs::create_directories(o.out);
  if (default_set) {
    const auto files = write_default_pictures(o.run_path, o.out, s);
    for (const auto& f : files) std::printf("%s\n", f.c_str());
    if (o.report) {
      const auto t0 = std::chrono::steady_clock::now();
      write_run_report(o.run_path, files, report);
      std::printf("%s  [%.2f s, %.0f kB]\n", report.c_str(), seconds_since(t0), double(fs::file_size(report)) / 1e3);
    }
    return 0;
  }
  std::unique_ptr<RunData> run;
  if (!o.run_path.empty()) run = std::make_unique<RunData>(o.run_path);
  const std::size_t snap = o.snapshot >= 0 ? std::size_t(o.snapshot) : (run && run->snapshot_count() > 0 ? run->snapshot_count() - 1 : 0);
  for (const auto& p : pictures) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string what = draw_picture(p, o, run.get(), snap, cam, s);
    std::printf("%s  [%.2f s]\n", what.c_str(), seconds_since(t0));
  }
  return 0;
}

}  // namespace

namespace {
std::atomic<int> g_stop{0};
extern "C" void on_signal(int) { g_stop.store(1); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "render_run: pictures of a finished agitated-bed run, drawn off-screen from its HDF5 file (no X server needed).\n"
      "With no --picture, writes the standard set (mixer views, base layer, torque, cell maps, tau_D of the\n"
      "hottest cell of the theta_sec 25 deg, n_d 3 system, W vs N_p,ave, W vs revolutions); --report also the\n"
      "run's page. PNG files are written as NAME.part and renamed when complete."};
  app.set_help_flag("-h,--help", "print this help and exit");
  Options o;
  add_options(app, o);
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  try {
    std::signal(SIGINT, on_signal);  // a picture being written is finished, the next one not begun
    std::signal(SIGTERM, on_signal);
    set_stop_flag(&g_stop);
    return render_pictures(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_run: %s%s\n", dynamic_cast<const Interrupted*>(&e) ? "" : "error: ", e.what());
    return exit_code_of(e);
  }
}
