// agitated_bed: the agitated-bed scene of ../shared/spec/hare-bed.md. Fills
// the vessel (or reuses the settled bed of an earlier run with the same
// inputs), spins the impeller up to a cyclic steady state, measures the
// chosen revolutions and writes one HDF5 file (+ XDMF) per run.
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <functional>
#include <thread>
#include <cstdio>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "host/file_lock.hpp"
#include "host/bed_config_file.hpp"
#include "host/bed_study.hpp"
#include "host/bed_study_table.hpp"
#include "host/bed_run.hpp"
#include "host/command_line.hpp"
#include "host/measurement_report.hpp"
#include "host/output_check.hpp"
#include "host/run_file.hpp"
#include "host/static_stress.hpp"
#include "render/static_plot.hpp"
#include "host/sweep.hpp"
#include "render/html_page.hpp"
#include "render/offscreen_window.hpp"
#include "render/pictures.hpp"
#include "render/run_report.hpp"

using namespace mixstress;

namespace {
std::atomic<int> g_stop{0};
extern "C" void on_signal(int) { g_stop.store(1); }

std::string checkpoint_path_of(const BedConfig& cfg) {
  return std::filesystem::path(cfg.output).replace_extension(".checkpoint.h5").string();
}

struct CaseOutcome {
  int exit_code = 0;
};

// The outputs of one case, checked before it starts (output_check.hpp): the
// run file and its XDMF sidecar are ours if an earlier run wrote them; an
// existing checkpoint is never replaced by a new run unless --overwrite
// (--resume continues it).
void check_case_outputs(const BedConfig& cfg, const std::string& resume, bool overwrite, bool no_pictures,
                        const std::string& pictures_dir) {
  std::vector<std::string> notes;
  check_output_path("--output", cfg.output, is_run_file, overwrite, &notes);
  const std::string xmf = std::filesystem::path(cfg.output).replace_extension(".xmf").string();
  check_output_path(
      "--output (its XDMF sidecar)", xmf, [](const std::string& p) { return text_starts_with(p, "<?xml version=\"1.0\" ?>\n<Xdmf"); },
      overwrite, &notes);
  check_output_path(
      "--output (its report)", render::default_report_path(cfg.output),
      [](const std::string& p) { return text_starts_with(p, render::kHtmlPageHead); }, overwrite, &notes);
  const std::string ckpt = checkpoint_path_of(cfg);
  if (!same_file_path(resume, ckpt) && std::filesystem::exists(ckpt) && !overwrite) {
    const std::string key = stored_scene_key(ckpt);
    if (key == run_key(cfg))
      throw IoError(
          fmt::format("{} is a checkpoint of this very run: continue it with --resume {}, or pass --overwrite to start "
                      "again and replace it",
                      ckpt, ckpt));
    throw IoError(
        fmt::format("{} exists and is not a checkpoint of this run ({}); a new run would replace it: move it, choose "
                    "another --output, or pass --overwrite",
                    ckpt, key.empty() ? "not a state file of this program" : "saved for other inputs"));
  }
  check_output_path(
      "--output (its checkpoint)", ckpt, [](const std::string&) { return true; }, true, &notes);
  check_output_folder("--settled-dir", cfg.settled_dir);
  if (!no_pictures) check_picture_folder("--pictures", pictures_dir.empty() ? render::default_picture_dir(cfg.output) : pictures_dir);
  for (const auto& n : notes) spdlog::info("{}", n);
}

// One run: progress on stderr, the run file, its pictures (unless
// no_pictures; into pictures_dir, default beside the run file), the report on
// stdout; with the scene's contact model.
// The finished run's answers on stdout.
void print_case_summary(const BedConfig& cfg, const BedResult& r) {
  std::printf("particles: %zu (%.4g kg%s), dt = %.3g s, dt/t_c = %.4f (%s); contact law %s, tangential %s; %s\n", r.particles,
              r.bed_mass_kg, cfg.half_vessel() ? " in the whole vessel: the half simulated" : "", r.dt_s, r.dt_over_tc,
              r.contact_time_pair.c_str(), cfg.contacts.model.c_str(), cfg.contacts.tangential.c_str(), cfg.precision.c_str());
  std::printf("settled bed: height %.1f mm, solid fraction %.3f (%s)\n", r.settled.height_m * 1e3, r.settled.solid_fraction,
              r.settled.reused      ? "reused"
              : r.settled.continued ? "settled now, continuing an interrupted settling"
                                    : "settled now");
  if (r.run.steady_revolution >= 0)
    std::printf("steady state after %.2f revolutions (half-revolution mean torques within %.0f %%)\n", r.run.steady_revolution,
                100 * cfg.steady_tolerance);
  else
    std::printf("steady state NOT reached within %.2f revolutions (time.max_spinup_revolutions); measured anyway\n",
                -r.run.steady_revolution);
  std::printf("mean impeller torque over %.3g measured revolution(s): %.4f N m\n", cfg.revolutions, r.mean_torque_measured_Nm);
  std::printf("largest overlap while stirred: %.4g mm, %.4f of the smallest radius\n", r.largest_overlap_m * 1e3,
              r.largest_overlap_m / r.smallest_radius_m);
  std::printf("%s", measurement_tables(r.systems, cfg.measurement.law, int(cfg.measurement.report_cell)).c_str());
  std::printf("%s", estimator_tables(r.estimators, r.systems).c_str());
  std::printf("measurement cost: %.2f %% of a step (a sampling instant every %g steps, %lld instants, cell sums %.0f us each)\n",
              100 * r.measurement_cost_fraction(), cfg.measurement.sample_steps, static_cast<long long>(r.measurement.sample_count()),
              r.measurement.sample_count() > 0 ? 1e6 * r.measurement.reduction_seconds() / double(r.measurement.sample_count()) : 0.0);
  std::printf("particles lost: %lld; wall time %.1f s; output %s (%.2f MB)\n", static_cast<long long>(r.particles_lost), r.wall_s,
              cfg.output.c_str(), double(std::filesystem::file_size(cfg.output)) / 1e6);
  if (!r.warnings.empty()) std::printf("warnings: %zu (on stderr, and in the run file's results/warnings)\n", r.warnings.size());
}

// study: a study's run (the reference writes the common steady state, a
// variant resumes from it).
struct StudyRole {
  std::string steady_state_path, resume_key;
  bool write_summary = false;  // the run file's summary beside it (run_summary_path)
};

template <class Model, class T>
CaseOutcome run_case_as(const BedConfig& cfg, const std::string& resume, bool no_pictures, const std::string& pictures_dir,
                        const StudyRole& study) {
  BedRunControl<Model, T> ctl;
  ctl.resume_path = resume;
  ctl.steady_state_path = study.steady_state_path;
  ctl.resume_key = study.resume_key;
  ctl.checkpoint_path = checkpoint_path_of(cfg);
  ctl.stop = &g_stop;
  const bool tty = isatty(STDERR_FILENO);
  const double rpm = cfg.geometry.rpm;
  ctl.progress = [&](const auto& s, const BedRunState& st, double steps_per_s) {
    const double rev = st.series.revolution.empty() ? 0 : st.series.revolution.back();
    double eta = -1;
    if (st.phase == BedPhase::measure && steps_per_s > 0 && rpm > 0) {
      const double left_rev = st.measure_start_rev + cfg.revolutions - rev;
      eta = left_rev * 60 / rpm / s.dt() / steps_per_s;
    }
    const std::string line =
        fmt::format("{}: t = {:.4f} s, revolution {:.3f}, {:.0f} steps/s{}", phase_name(st.phase), s.time_s, rev, steps_per_s,
                    eta >= 0 ? fmt::format(", ETA {:.0f} s", eta) : std::string(", ETA after steady state"));
    if (tty) std::fprintf(stderr, "\r%s   ", line.c_str());
    else spdlog::info("{}", line);
  };
  ctl.warn = [&](const std::string& w) {
    if (tty) std::fprintf(stderr, "\n");
    spdlog::warn("{}", w);
  };
  ctl.write_result = [&](const BedResult& res) {
    write_run_file(cfg.output, cfg, res);
    if (study.write_summary) write_run_summary(cfg.output);
  };
  ctl.settle_progress = [&](double time_s, double ke) {
    const std::string line =
        fmt::format("settle: t = {:.4f} s, kinetic energy {:.3g} J per particle (stops below {:.3g} J)", time_s, ke, cfg.settle_ke_J);
    if (tty) std::fprintf(stderr, "\r%s   ", line.c_str());
    else spdlog::info("{}", line);
  };
  spdlog::info("agitated bed: {:.4g} kg, d_med {:.3g} mm, span {:.3g}, {:.4g} rpm, {} blades, {} contacts{}, {}", cfg.bed_mass_kg,
               cfg.sizes.median_diameter_m * 1e3, cfg.sizes.span, rpm, cfg.blade, cfg.contacts.model,
               cfg.contacts.tangential == "history" ? "" : ", tangential " + cfg.contacts.tangential + " (no history)", cfg.precision);
  const BedResult r = run_agitated_bed(cfg, ctl);
  if (tty) std::fprintf(stderr, "\n");
  if (r.interrupted && r.settled.interrupted) {
    spdlog::warn("interrupted while settling: the partial bed is saved in {}; the next run with the same inputs continues it",
                 r.settled.partial_file);
    return {kExitInterrupted};
  }
  if (r.interrupted) {
    spdlog::warn("interrupted: checkpoint written to {}; continue with --resume {}", ctl.checkpoint_path, ctl.checkpoint_path);
    return {kExitInterrupted};
  }
  if (!r.stopped_by.empty()) {
    spdlog::error("{}", r.stopped_by);
    spdlog::error("the run stopped; what was computed until then is in {} (results/stopped_by)", cfg.output);
    return {kExitPhysics};
  }
  const std::string pictures = pictures_dir.empty() ? render::default_picture_dir(cfg.output) : pictures_dir;
  std::vector<std::string> drawn;
  bool complete = true;
  try {
    if (!no_pictures) complete = render::write_default_pictures_or_warn(cfg.output, pictures, &drawn);
  } catch (const Interrupted& e) {
    std::remove(ctl.checkpoint_path.c_str());  // (the run is finished)
    spdlog::warn("{}; the run file {} is complete: render_run {} draws them", e.what(), cfg.output, cfg.output);
    return {kExitInterrupted};
  }
  complete = render::write_run_report_or_warn(cfg.output, drawn) && complete;
  print_case_summary(cfg, r);
  std::fflush(stdout);
  std::remove(ctl.checkpoint_path.c_str());
  if (complete) return {0};
  spdlog::error("the run file {} is complete; what failed above is missing (exit code {})", cfg.output, int(kExitIo));
  return {kExitIo};
}

CaseOutcome run_case(const BedConfig& cfg, const std::string& resume, bool no_pictures, const std::string& pictures_dir = {},
                     const StudyRole& study = {}) {
  const RunOutputLock claim("--output", cfg.output);  // (after check_case_outputs: their messages come first)
  return with_bed_model(
      cfg.contacts,
      [&](auto m) {
        return run_case_as<typename decltype(m)::type, typename decltype(m)::real>(cfg, resume, no_pictures, pictures_dir, study);
      },
      cfg.precision);
}
// The settled bed (settled or read back from --settled-dir) with its
// impeller at rest: every layer's cell stresses by each estimator against
// the overburden and Janssen's solution, on stdout and as a plot in
// pictures_dir (none if empty); no run file.
template <class Model, class T>
int static_check_as(const BedConfig& cfg, const std::string& pictures_dir) {
  if (cfg.half_vessel())  // its layers' overburden and its sector (between the blades) are a whole vessel's
    throw InputError("--static-check measures a whole vessel (run.vessel = \"half\" was given): run it with --vessel whole");
  Simulation<T, Model> sim(3);
  build_bed_scene(sim, cfg);
  const SettledBed bed = settled_bed(sim, cfg);
  if (bed.interrupted) return 130;
  for (const auto& w : bed.warnings) spdlog::warn("{}", w);
  std::printf("settled bed: height %.1f mm, solid fraction %.3f (%s); the static check in %s\n", bed.height_m * 1e3, bed.solid_fraction,
              bed.reused ? "read back" : "settled now", cfg.precision.c_str());
  const StaticProfile profile = static_stress_profile(sim, cfg, bed.height_m);
  std::printf("%s", static_profile_table(profile).c_str());
  if (!pictures_dir.empty()) {
    const std::string png = (std::filesystem::path(pictures_dir) / "static_profile.png").string();
    std::filesystem::create_directories(pictures_dir);
    render::static_profile_plot(profile, png);
    std::printf("picture: %s\n", png.c_str());
  }
  return 0;
}

// Every flag's value; `given` holds the table's numbers (bed_params()).
struct Flags {
  std::string scene, resume, log_level = "info", output, settled_dir, blade, pictures, precision, vessel;
  bool force_dt = false, overwrite = false, no_pictures = false, static_check = false;
  std::string study, study_dir = "study";
  std::vector<double> sectors, divisions, sweep_d_med_mm;
  std::array<std::string, 4> estimator;  // estimator_options(), in order
  std::vector<double> given = std::vector<double>(bed_params().size(), 0);
};

void add_flags(CLI::App& app, Flags& f) {
  app.set_help_flag("-h,--help", "print this help (every flag with its unit and default) and exit");
  app.add_option("--scene", f.scene, "scene file (TOML)")->check(non_empty_path());
  app.add_option("--resume", f.resume, "continue from this checkpoint (same inputs)")->check(non_empty_path());
  app.add_option("--output", f.output, "run file (HDF5; an .xmf sidecar is written beside it) [default: agitated_bed.h5]")
      ->check(non_empty_path());
  app.add_option("--settled-dir", f.settled_dir, "folder of settled beds kept for reuse [default: .]")->check(non_empty_path());
  app.add_option("--blade", f.blade, "blade shape: retreat or flat [default: retreat]")->check(CLI::IsMember({"retreat", "flat"}));
  app.add_option("--precision", f.precision,
                 "the particles' floating point (run.precision): double or float (coarser: positions to ~4 nm at 5 cm; time, "
                 "angles and the measurement's sums stay double; docs/trade-study.md) [default: double]")
      ->check(CLI::IsMember({"double", "float"}));
  app.add_option("--vessel", f.vessel,
                 "what of the vessel is simulated (run.vessel): whole, or half (the half centred on the sectors, periodic across half "
                 "a turn: half the particles; torque and the bed's sums reported doubled) [default: whole]")
      ->check(CLI::IsMember({"whole", "half"}));
  app.add_flag("--force-dt", f.force_dt, "accept a time step above the stability limit t_c/5");
  app.add_flag("--overwrite", f.overwrite,
               "replace an existing output file that is not this program's run file, or a checkpoint (default: refuse before any work)");
  app.add_option("--pictures", f.pictures, "folder of the run's pictures (PNG, drawn at the end) [default: <output stem>_pictures]")
      ->check(non_empty_path());
  app.add_flag(
      "--static-check", f.static_check,
      "settle (or read back) the bed and, with the impeller at rest, print every layer's cell stresses by each estimator "
      "against the overburden and Janssen's solution; and plot them (static_profile.png in --pictures, unless --no-pictures); then exit (no run file)");
  app.add_flag("--no-pictures", f.no_pictures, "draw no pictures at the end (render_run redraws them from the run file)");
  app.add_option("--log-level", f.log_level, "trace, debug, info, warn, error [default: info]")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_option("--study", f.study,
                 "trade study (TOML: [study] revolutions, [[variant]] name + scene-file keys): the scene given is the reference; "
                 "variants that only measure otherwise start from its steady state; files in --study-dir, the table study.csv / study.md")
      ->check(existing_input_file());
  app.add_option("--study-dir", f.study_dir, "folder of the study's runs and tables [default: study]")->check(non_empty_path());
  app.add_option("--sweep-d-med-mm", f.sweep_d_med_mm,
                 "sweep: one run per median diameter [mm] (e.g. 2,3,4), files <output stem>_d<d>mm.h5 and <stem>_sweep.csv; "
                 "finished cases are read back, interrupted ones resume")
      ->delimiter(',')
      ->check(number_validator({0.1, 20, false, false, "mm"}));
  app.add_option("--sectors-deg", f.sectors, "measurement sector angles [deg] (default 10,25,40; file key measurement.sectors_deg)")
      ->delimiter(',')
      ->check(number_validator({0, 179.999, false, true, "deg"}));
  app.add_option("--divisions", f.divisions,
                 "radial = vertical divisions of the cell grids (default 2,3,4; file key measurement.divisions)")
      ->delimiter(',')
      ->check(number_validator({1, 20, true, false, ""}));
  for (std::size_t k = 0; k < estimator_options().size(); ++k) {
    const EstimatorOption& o = estimator_options()[k];
    std::vector<std::string> names(o.names.begin(), o.names.begin() + o.count());
    app.add_option(o.flag, f.estimator[k],
                   fmt::format("{} [default: {}; file key measurement.{}; the others are reported beside it]", o.help,
                               o.value(EstimatorChoice{}), o.key))
        ->check(CLI::IsMember(names));
  }
  BedConfig defaults;  // (ref() gives a reference into it)
  for (std::size_t k = 0; k < bed_params().size(); ++k) {
    const BedParam& p = bed_params()[k];
    if (p.flag.empty()) continue;
    const double def = p.ref(defaults) / p.scale;
    add_number(app, p.flag, f.given[k], fmt::format("{} [{}] (default {:g}; file key {}.{})", p.help, p.unit, def, p.section, p.key),
               p.rule());
  }
}

// The scene file, then the flags given on the command line over it.
BedConfig config_of(const Flags& f, const CLI::App& app) {
  BedConfig cfg;
  if (!f.scene.empty()) apply_scene_file(f.scene, cfg);
  for (std::size_t k = 0; k < bed_params().size(); ++k) {
    const BedParam& p = bed_params()[k];
    if (!p.flag.empty() && app.count(p.flag) > 0) p.ref(cfg) = f.given[k] * p.scale;
  }
  if (!f.output.empty()) cfg.output = f.output;
  if (!f.settled_dir.empty()) cfg.settled_dir = f.settled_dir;
  if (!f.blade.empty()) cfg.blade = f.blade;
  if (!f.precision.empty()) cfg.precision = f.precision;
  if (!f.vessel.empty()) cfg.vessel = f.vessel;
  if (f.force_dt) cfg.force_dt = 1;
  if (!f.sectors.empty()) cfg.measurement.sectors_deg = f.sectors;
  if (!f.divisions.empty()) cfg.measurement.divisions = f.divisions;
  for (std::size_t k = 0; k < estimator_options().size(); ++k)
    if (!f.estimator[k].empty()) estimator_options()[k].apply(cfg.measurement.estimator, f.estimator[k], estimator_options()[k].flag);
  return cfg;
}

#include "agitated_bed_sweep.hpp"  // run_sweep, own_checkpoint, on the case runner above
#include "agitated_bed_study.hpp"  // run_study, on the case runner above

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "agitated_bed: DEM of the agitated bed (spheres stirred by a retreat-curve impeller).\n"
      "Defaults are the reference case (3 mm, 250 g, 78 rpm, dt = 7.5e-7 s). A scene file (TOML, units in the\n"
      "key names, e.g. [impeller] rpm = 78) sets any parameter; flags override the file."};
  Flags f;
  add_flags(app, f);
  app.footer(scene_file_keys());
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  // Log lines, errors included, go to stderr; stdout has the results only.
  spdlog::set_default_logger(spdlog::stderr_color_mt("agitated_bed"));
  spdlog::set_level(spdlog::level::from_str(f.log_level));
  spdlog::set_pattern("[%H:%M:%S] [%^%l%$] %v");
  try {
    const BedConfig cfg = config_of(f, app);
    validate_bed_config(cfg);
    if (cfg.threads > 0) omp_set_num_threads(int(cfg.threads));
    for (const auto& w : scene_warnings(cfg)) spdlog::warn("{}", w);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    render::set_stop_flag(&g_stop);
    // A sweep or a study resumes its own cases from their checkpoints: a
    // --resume beside it would be ignored.
    if (!f.resume.empty() && (!f.sweep_d_med_mm.empty() || !f.study.empty()))
      throw UsageError(
          fmt::format("--resume {} with {}: a {} resumes its interrupted cases by itself; run the same command without --resume", f.resume,
                      f.study.empty() ? "--sweep-d-med-mm" : "--study", f.study.empty() ? "sweep" : "study"));
    if (!f.sweep_d_med_mm.empty()) return run_sweep(cfg, f);
    if (!f.study.empty()) return run_study(cfg, f);
    if (f.static_check) {
      check_output_folder("--settled-dir", cfg.settled_dir);  // the settled bed's cache: checked before any work, as for a run
      const std::string pictures = f.no_pictures        ? std::string()
                                   : f.pictures.empty() ? render::default_picture_dir(cfg.output)
                                                        : f.pictures;
      if (!pictures.empty()) check_picture_folder("--pictures", pictures);
      return with_bed_model(
          cfg.contacts, [&](auto m) { return static_check_as<typename decltype(m)::type, typename decltype(m)::real>(cfg, pictures); },
          cfg.precision);
    }
    check_case_outputs(cfg, f.resume, f.overwrite, f.no_pictures, f.pictures);
    if (!f.resume.empty()) check_state_file("--resume", f.resume, run_key(cfg), cfg.precision == "float" ? 4 : 8);
    return run_case(cfg, f.resume, f.no_pictures, f.pictures).exit_code;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return exit_code_of(e);
  }
}
