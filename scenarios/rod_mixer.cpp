// rod_mixer: rods (sphero-cylinders) in a vertical-axis mixer
// (../shared/spec/rod-mixer.md; host/rod_mixer.hpp). Fill by mass at
// random clear of the impeller, settle with the impeller at rest (cached by
// the inputs' key), spin up until two successive half-revolution mean
// torques agree, then the measured revolutions: every rod's internal loads
// and surface stresses sampled (host/rod_stress_sampler.hpp), reported on
// stdout (profiles against s/L and phi, the distribution of the largest
// maximum absolute principal stress with its Weibull tail, where in the
// vessel the high stresses are) and in the run file (HDF5).
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <filesystem>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "host/command_line.hpp"
#include "host/file_lock.hpp"
#include "host/hdf5_file.hpp"
#include "host/output_check.hpp"
#include "host/rod_mixer.hpp"
#include "host/rod_mixer_run.hpp"
#include "host/rod_mixer_settle.hpp"
#include "host/rod_run_file.hpp"
#include "host/rod_run_summary.hpp"
#include "host/rod_stress_map.hpp"
#include "host/rod_stress_report.hpp"
#include "host/scene_config.hpp"
#include "host/state_file.hpp"
#include "render/html_page.hpp"
#include "render/offscreen_window.hpp"
#include "render/run_report.hpp"
#include "scenarios/rod_mixer_cli.hpp"

using namespace mixstress;
using namespace mixstress::rod_mixer_cli;

namespace mixstress::rod_mixer_cli {

// <output stem>.checkpoint.h5, beside the run file.
std::string checkpoint_path_of(const Options& o) { return std::filesystem::path(o.output).replace_extension(".checkpoint.h5").string(); }

namespace {

std::atomic<int> g_stop{0};
extern "C" void on_signal(int) { g_stop.store(1); }

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// --bench-steps: from the settled bed with the impeller turning, blocks of
// one sample interval's steps, every other block ending in a sample (the
// bed changes as the impeller starts, so the two kinds alternate): the
// step rate without and with the sampling, what a measured revolution
// costs; printed, nothing written.
int bench(Sim& sim, int body, const Options& o) {
  const RodMixerConfig& c = o.c;
  sim.bodies()[std::size_t(body)].omega_rad_s = c.geometry.omega_rad_s();
  const std::int64_t every = std::max<std::int64_t>(1, std::llround(c.sample_interval_s / sim.dt()));
  const std::int64_t blocks = std::max<std::int64_t>(2, 2 * (o.bench_steps / (2 * every)));
  const double steps_per_rev = 2 * M_PI / c.geometry.omega_rad_s() / sim.dt();
  for (int k = 0; k < 200; ++k) sim.step();  // the lists built, the buffers grown
  RodStressSampler sampler(c.stress);
  RodPointLoads<double> rec;
  double wall[2] = {0, 0};
  for (std::int64_t b = 0; b < blocks; ++b) {
    const bool sampled = b % 2 == 1;
    const double t0 = now_s();
    for (std::int64_t k = 1; k < every; ++k) sim.step();
    sim.step(sampled ? &rec : nullptr);
    if (sampled) sampler.sample(sim.particles, rec, sim.settings().gravity_m_s2, sim.time_s);
    wall[sampled] += now_s() - t0;
  }
  const double steps = double(blocks / 2 * every), plain = wall[0] / steps, with = wall[1] / steps;
  std::printf(
      "bench: %zu rods, %d thread%s, %lld blocks of %lld steps: %.0f steps/s without the sampling, %.0f steps/s with a sample "
      "per block (%.3g ms per sample); a revolution (%.4g steps) %.0f s of wall time, the sampling %.1f %% of it\n",
      sim.particles.size(), omp_get_max_threads(), omp_get_max_threads() > 1 ? "s" : "", (long long)blocks, (long long)every, 1 / plain,
      1 / with, 1e3 * (wall[1] - wall[0]) / double(blocks / 2), steps_per_rev, steps_per_rev * with, 100 * (1 - plain / with));
  return 0;
}

}  // namespace

int run(Options& o) {
  const RunOutputLock claim("--output", o.output);  // (after prepare's checks of it: their messages come first)
  if (o.threads > 0) omp_set_num_threads(o.threads);
  Sim sim(3);
  const int body = build_rod_mixer(sim, o.c);
  const RodMixerConfig& c = o.c;
  std::printf("rod_mixer: %zu rod%s of AR %.3g (d = %.3g mm, %.4g kg), vessel R = %.4g mm, %d flat blades, %.4g rpm, %d thread%s\n",
              sim.particles.size(), sim.particles.size() == 1 ? "" : "s", c.aspect_ratio, c.diameter_m * 1e3, c.fill_mass_kg,
              c.geometry.vessel_radius_m * 1e3, c.geometry.blade_count, c.geometry.rpm, omp_get_max_threads(),
              omp_get_max_threads() > 1 ? "s" : "");
  for (const std::string& w : clearance_warnings(c.geometry, c.radius_m(), c.rod_length_m())) std::printf("warning: %s\n", w.c_str());
  if (!settle_rod_mixer(sim, c, {o.settled, o.checkpoint_minutes, o.stop_after_settle_steps, &g_stop})) return kExitInterrupted;
  if (o.bench_steps > 0) return bench(sim, body, o);
  std::printf("dt = %.4g s (%.3g of the shortest contact time)\n", sim.dt(), c.dt_fraction);
  double top = 0;
  for (const Vec3<double>& x : sim.particles.position) top = std::max(top, x.z);
  std::printf("settled bed: highest rod centre %.4g mm\n", top * 1e3);
  RodMixerRunState st{0, 0, 0, 0, 0, 0, 0, 0, {}, {}, RodStressSampler(c.stress), {}};
  st.settled_top_m = top;
  if (!o.resume.empty()) {
    load_state(sim, o.resume, rod_mixer_run_key(c), [&](const h5::File& f) { detail::read_rod_run_state(f, st); });
    std::printf("resumed from %s at t = %.4f s (%s)\n", o.resume.c_str(), sim.time_s,
                st.phase == 0 ? "spinning up" : fmt::format("measuring, {} samples", st.sampler.samples).c_str());
  }
  sim.bodies()[std::size_t(body)].omega_rad_s = c.geometry.omega_rad_s();
  RodRunControl ctl;
  ctl.checkpoint_path = checkpoint_path_of(o);
  ctl.checkpoint_minutes = o.checkpoint_minutes;
  ctl.stop_after_samples = o.stop_after_samples;
  ctl.stop_after_spinup_steps = o.stop_after_spinup_steps;
  ctl.stop = &g_stop;
  const double wall0 = now_s();
  if (!advance_rod_mixer(sim, body, c, st, ctl)) {
    std::fprintf(stderr, "\nrod_mixer: interrupted: checkpoint written to %s; continue with --resume %s\n", ctl.checkpoint_path.c_str(),
                 ctl.checkpoint_path.c_str());
    return kExitInterrupted;
  }
  std::printf("spin-up: %.1f rev, mean torque of the last half revolution %.5g N m (%s)\n", 0.5 * st.half_revolutions,
              st.last_half_torque_Nm, st.steady ? "steady: within the tolerance of the one before" : "revolution cap: not steady");
  const RodStressSummary sum = summarize_rod_stresses(st.sampler, c.tail_quantile);
  std::string report = rod_stress_report(st.sampler, sum, c.tail_quantile);
  const StressPlaces pl = stress_places(st.sampler.peaks, st.places, sum.weibull.threshold, c.geometry, c.diameter_m);
  report += fmt::format(
      "  where: of the {} rod-samples above the tail threshold (of all {}): base layer (centre below one diameter) {:.1f} % ({:.1f} %), "
      "in front of a blade (first third of its sector ahead) {:.1f} % ({:.1f} %), outer radial third {:.1f} % ({:.1f} %)\n",
      pl.high, pl.all, 100 * pl.base_high, 100 * pl.base_all, 100 * pl.front_high, 100 * pl.front_all, 100 * pl.outer_high,
      100 * pl.outer_all);
  report += stress_map_table(vessel_stress_map(st.sampler.peaks, st.places, sum.weibull.threshold, c.geometry, c.diameter_m), "vessel map");
  report += stress_map_table(base_stress_map(st.sampler.peaks, st.places, sum.weibull.threshold, c.geometry, c.diameter_m),
                             "base-layer map (centres below one diameter)");
  const RodRunSummary head = rod_run_summary(c, sim.particles.size(), st, sum, pl);
  report += fmt::format("  the largest rod-sample: {:.4g} Pa at s/L = {:.3f}, r = {:.4g} mm, z = {:.4g} mm, {:.3g} deg ahead of a blade\n",
                        head.max_Pa, head.max_s_over_L, head.max_r_m * 1e3, head.max_z_m * 1e3, head.max_ahead_deg);
  report +=
      fmt::format("  mean impeller torque {:.5g} N m over {:.3g} measured revolutions\n", head.mean_torque_Nm, c.measured_revolutions);
  report += fmt::format(
      "  wall time {:.1f} s after settling ({:.1f} s this part), {:.1f} s per measured revolution on {} thread{}; the sampling "
      "takes {:.1f} % of the measured phase's wall time\n",
      head.wall_s, now_s() - wall0, head.wall_s_per_revolution, omp_get_max_threads(), omp_get_max_threads() > 1 ? "s" : "",
      100 * head.sampling_share);
  std::printf("\n%s", report.c_str());
  write_rod_run_file(o.output, o.c, sim, st, sum, report);
  std::printf("run written to %s\n", o.output.c_str());
  std::remove(ctl.checkpoint_path.c_str());
  std::vector<std::string> pictures;
  bool drawn = true;
  try {
    drawn = o.no_pictures || draw_pictures(o, sim, body, st, sum, pictures);
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "\nrod_mixer: %s; the run file %s is complete\n", e.what(), o.output.c_str());
    return kExitInterrupted;
  }
  if (write_report(o, head, report, pictures) && drawn) return 0;
  std::fprintf(stderr, "rod_mixer: the run file %s is complete; what failed above is missing (exit code %d)\n", o.output.c_str(), kExitIo);
  return kExitIo;
}

void add_flags(CLI::App& app, Options& o) {
  RodMixerConfig& c = o.c;
  add_number(app, "--aspect-ratio", c.aspect_ratio, "rod length (with caps) / diameter [-], 1 a sphere",
             NumberRule{1, 20, false, false, ""})
      ->capture_default_str();
  add_number(app, "--diameter-mm", o.diameter_mm, "rod diameter [mm]", NumberRule{0.5, 20, false, false, "mm"})->capture_default_str();
  add_number(app, "--fill-kg", o.fill_kg, "mass of rods [kg]", NumberRule{0, 100, false, true, "kg"})->capture_default_str();
  add_number(app, "--rpm", o.rpm, "impeller speed, anticlockwise from above [rev/min]", NumberRule{0, 2000, false, true, "rev/min"})
      ->capture_default_str();
  add_number(app, "--friction", c.friction_rod, "rod-rod sliding friction [-]", NumberRule{0, 10, false, false, ""})->capture_default_str();
  add_number(app, "--wall-friction", c.friction_wall, "rod-wall sliding friction [-]", NumberRule{0, 10, false, false, ""})
      ->capture_default_str();
  add_number(app, "--blades", c.geometry.blade_count, "number of flat blades", NumberRule{1, 8, true, false, ""})->capture_default_str();
  add_number(app, "--dt-fraction", c.dt_fraction, "time step / shortest contact time [-]", NumberRule{0, 0.2, false, true, ""})
      ->capture_default_str();
  add_number(app, "--settle-max-s", c.settle_max_s, "longest settling, simulated [s]", NumberRule{0, 100, false, true, "s"})
      ->capture_default_str();
  add_number(app, "--ke-per-rod-J", c.ke_per_rod_J, "settled below this kinetic energy per rod [J]", NumberRule{0, 1, false, true, "J"})
      ->capture_default_str();
  add_number(app, "--max-spinup-rev", c.max_spinup_revolutions, "longest spin-up [rev]", NumberRule{0.5, 100, false, false, "rev"})
      ->capture_default_str();
  add_number(app, "--measured-rev", c.measured_revolutions, "measured revolutions [rev]", NumberRule{0, 100, false, true, "rev"})
      ->capture_default_str();
  add_number(app, "--sample-ms", o.sample_ms, "interval between stress samples, simulated [ms]", NumberRule{0, 1e4, false, true, "ms"})
      ->capture_default_str();
  add_number(app, "--sections", c.stress.sections, "sections along the cylindrical part, odd", NumberRule{1, 1001, true, false, ""})
      ->capture_default_str();
  add_number(app, "--angles", c.stress.angles, "points around each section", NumberRule{1, 3600, true, false, ""})->capture_default_str();
  add_number(app, "--weibull-tail-quantile", c.tail_quantile, "the Weibull fit takes the samples above this quantile [-]",
             NumberRule{0, 0.999, false, false, ""})
      ->capture_default_str();
  add_number(app, "--seed", c.seed, "placement seed", NumberRule{0, 4e9, true, false, ""})->capture_default_str();
  add_number(app, "--threads", o.threads, "threads (0: OMP_NUM_THREADS or all cores)", NumberRule{0, 256, true, false, ""});
  app.add_option("--output", o.output, "run file (HDF5)")->check(non_empty_path())->capture_default_str();
  app.add_option("--settled", o.settled, "cache of the settled bed (HDF5): loaded if it holds these inputs, else written")
      ->check(non_empty_path())
      ->capture_default_str();
  app.add_option("--resume", o.resume, "continue the run from this checkpoint (the same inputs)")->check(non_empty_path());
  add_number(app, "--checkpoint-minutes", o.checkpoint_minutes, "wall time between checkpoints [min]",
             NumberRule{0, 1e6, false, true, "min"})
      ->capture_default_str();
  add_number(app, "--stop-after-samples", o.stop_after_samples, "checkpoint and stop after this many samples (tests of the restart)",
             NumberRule{0, 1e12, true, false, ""})
      ->group("");
  add_number(app, "--bench-steps", o.bench_steps,
             "benchmark: time this many steps from the settled bed without and with the sampling, print, write nothing",
             NumberRule{0, 1e9, true, false, ""});
  add_number(app, "--stop-after-spinup-steps", o.stop_after_spinup_steps, "checkpoint and stop in the spin-up past this step (tests)",
             NumberRule{0, 1e12, true, false, ""})
      ->group("");
  add_number(app, "--stop-after-settle-steps", o.stop_after_settle_steps, "checkpoint and stop the settling past this step (tests)",
             NumberRule{0, 1e12, true, false, ""})
      ->group("");
  app.add_option("--pictures", o.pictures, "folder of the run's pictures (PNG, drawn at the end) [default: <output stem>_pictures]");
  app.add_flag("--no-pictures", o.no_pictures, "draw no pictures at the end");
  app.add_flag("--overwrite", o.overwrite, "replace an existing --output, --settled, XDMF or report file that this program did not write")
      ->configurable(false);  // a scene file does not decide what may be overwritten
  // The scene file sets the same options as the flags, by the same names and
  // units, through the same checks; a key that is no flag is an error.
  app.set_config("--scene", "",
                 "scene file (TOML): keys are the flags' names without the dashes, e.g. fill-kg = 0.24; flags given "
                 "on the command line override it")
      ->check(existing_input_file());
  app.config_formatter(std::make_shared<TomlFlagFile>());
  app.allow_config_extras(CLI::config_extras_mode::error);
}

// The config's fields from the flags' units.
void derive_inputs(Options& o) {
  o.c.diameter_m = o.diameter_mm * 1e-3;
  o.c.fill_mass_kg = o.fill_kg;
  o.c.geometry.rpm = o.rpm;
  o.c.sample_interval_s = o.sample_ms * 1e-3;
}

void prepare(Options& o) {
  derive_inputs(o);
  try {                  // the scene's inputs before any file is touched
    o.c.stress.check();  // (each rule on one input: from a flag, a usage error)
  } catch (const InputError& e) {
    if (o.inputs_are_flags) throw UsageError(e.what());
    throw;
  }
  check_rod_mixer(o.c);  // (the scene as a whole, e.g. a vessel overfilled: an input error)
  const std::string ckpt = checkpoint_path_of(o);
  check_distinct_files({{"--output", o.output},
                        {"--settled", o.settled},
                        {"--output (its checkpoint)", ckpt},
                        {"--settled (its settling checkpoint)", rod_settling_path(o.settled)}});
  if (!o.resume.empty()) check_distinct_files({{"--resume", o.resume}, {"--output", o.output}, {"--settled", o.settled}});
  check_output_path(
      "--output", o.output,
      [](const std::string& p) {
        try {
          return h5::File::open(p).has("rod_mixer");
        } catch (const std::exception&) {
          return false;
        }
      },
      o.overwrite);
  check_output_path(
      "--output (its XDMF sidecar)", std::filesystem::path(o.output).replace_extension(".xmf").string(),
      [](const std::string& p) { return text_starts_with(p, kRodXdmfHead); }, o.overwrite);
  check_output_path(
      "--output (its report)", render::default_report_path(o.output),
      [](const std::string& p) { return text_starts_with(p, render::kHtmlPageHead); }, o.overwrite);
  check_output_path(
      "--settled", o.settled, [](const std::string& p) { return stored_scene_key(p).rfind("rod_mixer settled", 0) == 0; }, o.overwrite);
  check_output_path(
      "--settled (its settling checkpoint)", rod_settling_path(o.settled),
      [](const std::string& p) { return stored_scene_key(p).rfind("rod_mixer settling", 0) == 0; }, o.overwrite);
  // A checkpoint in the way (not the one resumed from) is replaced only with --overwrite.
  if ((o.resume.empty() || !same_file_path(o.resume, ckpt)) && std::filesystem::exists(ckpt) && !o.overwrite) {
    if (stored_scene_key(ckpt) == rod_mixer_run_key(o.c))
      throw UsageError(
          fmt::format("{} exists (the checkpoint of an unfinished run of this --output): continue it with --resume {}, or pass "
                      "--overwrite to replace it",
                      ckpt, ckpt));
    throw UsageError(
        fmt::format("{} exists and is not a checkpoint of this run; a run would replace it, and remove it at its end: move "
                    "it, choose another --output, or pass --overwrite",
                    ckpt));
  }
  if (o.pictures.empty())
    o.pictures = (std::filesystem::path(o.output).parent_path() / (std::filesystem::path(o.output).stem().string() + "_pictures")).string();
  if (!o.no_pictures) check_picture_folder("--pictures", o.pictures);
  if (!o.resume.empty()) check_state_file("--resume", o.resume, rod_mixer_run_key(o.c), int(sizeof(double)));  // before the settling
}

}  // namespace mixstress::rod_mixer_cli

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // a long run's or study's log, redirected to a file, is read as it grows
  CLI::App app{"rod_mixer: rods stirred in a vertical-axis mixer; their internal loads, moments and beam stresses"};
  Options o;
  add_flags(app, o);
  StudyFlags study;
  add_study_flags(app, study);
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  try {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    render::set_stop_flag(&g_stop);
    if (wants_study(study)) return run_study(app, study, o);
    o.inputs_are_flags = app.get_option("--scene")->count() == 0;
    prepare(o);
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rod_mixer: error: %s\n", e.what());
    return exit_code_of(e);
  }
}
