// bench_mixer: speed of the engine on the stirred bed. Settles N spheres in
// the 94 mm vessel, stirs them for at least --stir-time, then times --steps
// steps on 1..nproc threads (or on --threads N) from the same stirred state.
// The last line printed is "particle-steps/s: VALUE" for the timed segment
// (the largest thread count when several are run; with --repeats K, the
// median of its K runs).
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <vector>

#include "host/bed_config.hpp"
#include "host/command_line.hpp"
#include "host/machine.hpp"
#include "host/mixer_scene.hpp"
#include "host/output_check.hpp"
#include "host/state_file.hpp"
#include "host/text_file.hpp"
#include "bench_segment.hpp"

using namespace mixstress;

namespace {
using namespace bench;

struct Options {
  std::string preset = "reference";
  std::string blade;
  double hub_mm = -1, root_mm = -1, tip_mm = -1, bottom_mm = -1, top_mm = -1, thickness_mm = -1, sweep_deg = -1;
  double shaft_mm = -1, shaft_bottom_mm = -1;
  std::size_t particles = 13600;
  double diameter_mm = 3.0;
  double rpm = 78;
  double dt_s = 7.5e-7;
  int threads = 0;  // 0: 1..nproc
  std::int64_t steps = 20000;
  int repeats = 1;  // timed runs per thread count
  double stir_time_s = 0.1;
  double settle_max_s = 0.3;
  double skin_mm = -1;
  double near_shell = 0.1;
  std::string precision = "double";
  std::string vessel = "whole";  // or "half": the half x >= 0, periodic across half a turn, --particles / 2 in it
  std::string csv = "bench_mixer.csv";
  std::uint64_t seed = 1;
  std::string state_path;            // stirred state cache
  std::vector<std::string> contact;  // KEY=VALUE, keys of the agitated bed's [contact] section
};

using Model = SpringDashpotFrictionRolling;

constexpr const char* kCsvHeader =
    "threads,steps,particles,seconds,particle_steps_per_s,speedup,efficiency,sort_s,neighbour_list_s,pair_forces_s,"
    "gather_walls_kick_s,kick_drift_s,mean_torque_z_Nm,contacts_per_particle,neighbour_builds,runs,rate_min,rate_max,"
    "gather_s,walls_s,integrate_s,scene,machine\n";

// Settling ends below this kinetic energy per particle, checked every
// kSettleCheckSteps steps; stirring runs in chunks of kStirChunkSteps.
constexpr double kSettleKeJ = 1e-9;
constexpr std::int64_t kSettleCheckSteps = 4000, kStirChunkSteps = 4000;

// The scene of the options: the geometry with the shaft up to the top of a
// domain tall enough for the loose lattice (about 1.45 x the settled
// height), the spec's contacts (with the --contact values), the settings.
MixerScene bench_scene(const Options& o, const MixerGeometry& g, const HareContacts& contacts) {
  MixerScene m;
  m.geometry = g;
  m.contacts = contacts;
  m.settings.dt_s = o.dt_s;
  if (o.skin_mm > 0) m.settings.skin_m = o.skin_mm * 1e-3;
  m.settings.near_shell_fraction = o.near_shell;
  const double d = o.diameter_mm * 1e-3;
  m.geometry.shaft_top_m = lattice_domain_top(g, d, double(o.particles));
  set_mixer_domain(m, d);
  return m;
}

// Everything that determines the stirred state: the scene (geometry,
// contacts, settings, domain), the fill, the settling and the stirring.
template <class T>
std::string bench_state_key(const Options& o, const MixerScene& m) {
  return fmt::format("bench_mixer v4 {} n={} d={} seed={} settle_ke={} settle_max={} settle_check={} stir={} stir_chunk={} {}{}",
                     sizeof(T) == 8 ? "double" : "float", o.particles, o.diameter_mm * 1e-3, o.seed, kSettleKeJ, o.settle_max_s,
                     kSettleCheckSteps, o.stir_time_s, kStirChunkSteps, mixer_scene_key(m), o.vessel == "half" ? " vessel=half" : "");
}

// The stirred state: loaded from --state if it holds these inputs, else
// settled and stirred (and saved there).
template <class Sim>
void stirred_state(Sim& sim, const Options& o, const MixerScene& scene, int impeller, const std::string& key) {
  using T = typename Sim::Real;
  const bool tty = isatty(STDERR_FILENO);
  if (!o.state_path.empty() && state_key(o.state_path) == key) {
    load_state(sim, o.state_path, key);
    std::printf("stirred state loaded from %s (t = %.4f s)\n", o.state_path.c_str(), sim.time_s);
    return;
  }
  if (!o.state_path.empty() && !state_key(o.state_path).empty())
    std::printf("the stirred state in %s is of other inputs: settling and stirring anew\n", o.state_path.c_str());
  const double d = o.diameter_mm * 1e-3;
  if (o.vessel == "half") {
    place_on_lattice(sim, scene.geometry, std::vector<double>(o.particles / 2, d), scene.contacts.density_kg_m3, kParticle, o.seed,
                     half_vessel_lattice(mixer_half_turn(scene.geometry, 0), lattice_spacing(d)));
  } else {
    fill_mixer(sim, scene, std::vector<double>(o.particles, d), o.seed);
  }
  sim.prepare();
  double t_wall = now_s();
  const SettleReport st = settle<T, Model>(sim, kSettleKeJ, o.settle_max_s, kSettleCheckSteps, [&](const Sim& s, double ke) {
    std::fprintf(stderr, tty ? "\rsettle: t = %.3f s, KE/particle = %.3g J   " : "settle: t = %.3f s, KE/particle = %.3g J\n", s.time_s,
                 ke);
  });
  double zmax = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i)
    zmax = std::max(zmax, double(sim.particles.position[i].z + sim.particles.radius[i]));
  std::fprintf(stderr, "\n");
  std::printf("settled: %.3f s simulated (%s), KE/particle %.3g J, top of bed %.1f mm, %.1f s wall\n", st.time_s,
              st.converged ? "converged" : "time limit", st.ke_per_particle_J, zmax * 1e3, now_s() - t_wall);
  t_wall = now_s();
  const double t_stir0 = sim.time_s, rpm = scene.geometry.rpm;
  while (sim.time_s - t_stir0 < o.stir_time_s) {
    sim.run(kStirChunkSteps);
    const double rev = (sim.time_s - t_stir0) * rpm / 60;
    std::fprintf(stderr,
                 tty ? "\rstir: t = %.3f s, revolution %.3f, Tz = %.4f N m   " : "stir: t = %.3f s, revolution %.3f, Tz = %.4f N m\n",
                 sim.time_s - t_stir0, rev, double(sim.body_load(impeller).torque.z));
  }
  std::fprintf(stderr, "\n");
  std::printf("stirred: %.3f s (%.3f rev), %.1f s wall\n", sim.time_s - t_stir0, (sim.time_s - t_stir0) * rpm / 60, now_s() - t_wall);
  if (!o.state_path.empty()) {
    save_state(sim, o.state_path, key);
    std::printf("stirred state saved to %s\n", o.state_path.c_str());
  }
}

// Round r times every thread count once, so a drift of the machine's speed
// (this VM: +-15-25 % within minutes) spreads over all counts. Returns the
// runs of each count.
template <class Sim>
std::vector<std::vector<Segment>> time_rounds(const Sim& sim, const Options& o, const std::vector<int>& counts, int impeller) {
  std::vector<std::vector<Segment>> runs(counts.size());
  for (int r = 0; r < o.repeats; ++r) {
    double round_base = 0;
    for (std::size_t c = 0; c < counts.size(); ++c) {
      const Segment seg = time_segment(sim, counts[c], o.steps, impeller);
      if (counts[c] == 1) round_base = seg.rate;
      std::printf("\n");
      if (o.repeats > 1) std::printf("run %d of %d, ", r + 1, o.repeats);
      print_segment(seg, round_base, o.steps);
      if (!runs[0].empty() && seg.torque_sum != runs[0][0].torque_sum)
        std::printf("  warning: the torque differs from the first run's (%.17g against %.17g): the runs are not bitwise identical\n",
                    seg.torque_sum, runs[0][0].torque_sum);
      runs[c].push_back(seg);
    }
  }
  return runs;
}

// The scaling table (per thread count, the medians), as CSV.
// scene: one line without commas, for the plot's title.
std::string scaling_csv(const Options& o, std::size_t particles, const std::vector<int>& counts, const std::vector<Segment>& med,
                        const std::vector<std::vector<Segment>>& runs, double base_rate, const std::string& scene) {
  std::ostringstream csv;
  csv << kCsvHeader;
  for (std::size_t c = 0; c < counts.size(); ++c) {
    const Segment& m = med[c];
    // No 1-thread run: no speed-up to give (empty fields, not NaN).
    csv << counts[c] << ',' << o.steps << ',' << particles << ',' << m.seconds << ',' << m.rate << ',';
    if (base_rate > 0) csv << m.rate / base_rate << ',' << m.rate / base_rate / counts[c];
    else csv << ',';
    for (double x : m.timers.seconds) csv << ',' << x;
    // The torque to every digit: two builds or machines compare bit for bit.
    csv << ',' << std::setprecision(17) << m.torque_sum / double(o.steps) << std::setprecision(6);
    csv << ',' << m.contacts_per_particle << ',' << m.builds << ',' << runs[c].size() << ',' << m.rate_min << ',' << m.rate_max;
    for (double x : m.timers.finish_phase_s) csv << ',' << x;
    csv << ',' << scene << ',' << machine_description() << '\n';
  }
  return csv.str();
}

template <class T>
int run(const Options& o, const MixerScene& scene) {
  using Sim = Simulation<T, Model>;
  const int nproc = omp_get_num_procs();
  omp_set_num_threads(nproc);
  Sim sim(3);
  const int impeller = build_mixer_scene(sim, scene);
  if (o.vessel == "half") sim.set_half_turn_periodic(mixer_half_turn(scene.geometry, 0));
  const MixerGeometry& geom = scene.geometry;
  for (const auto& w : clearance_warnings(geom, 0.5 * o.diameter_mm * 1e-3, o.diameter_mm * 1e-3))
    std::fprintf(stderr, "warning: %s\n", w.c_str());
  stirred_state(sim, o, scene, impeller, bench_state_key<T>(o, scene));
  const auto tc = sim.contact_time_report();
  std::printf("scene: %zu spheres of %.3g mm, %s blades, %.4g rpm, dt = %.3g s, dt/t_c = %.4f (t_c = %.4g s, %s), skin %.3g mm, %s\n",
              sim.particles.size(), o.diameter_mm, geom.blade == BladeShape::flat ? "flat" : "retreat-curve", geom.rpm, sim.dt(),
              sim.dt() / tc.contact_time_s, tc.contact_time_s, tc.pair.c_str(), sim.skin() * 1e3, sizeof(T) == 8 ? "double" : "float");
  std::printf("largest overlap / radius at the start of timing: %.4f\n", sim.deepest_contact().relative);
  std::vector<int> counts;
  if (o.threads > 0) counts.push_back(o.threads);
  else
    for (int t = 1; t <= nproc; ++t) counts.push_back(t);
  const std::vector<std::vector<Segment>> runs = time_rounds(sim, o, counts, impeller);
  // Per thread count, the median of the runs (the kernels' medians each).
  std::vector<Segment> med(counts.size());
  for (std::size_t c = 0; c < counts.size(); ++c) med[c] = median_segment(runs[c]);
  double base_rate = 0;
  for (std::size_t c = 0; c < counts.size(); ++c)
    if (counts[c] == 1) base_rate = med[c].rate;
  if (o.repeats > 1) {
    std::printf("\nmedians of %d runs per thread count:\n", o.repeats);
    for (std::size_t c = 0; c < counts.size(); ++c) {
      std::printf("  threads %d: %.4g particle-steps/s (runs %.4g-%.4g)", counts[c], med[c].rate, med[c].rate_min, med[c].rate_max);
      if (base_rate > 0) std::printf(", speed-up %.2f, efficiency %.2f", med[c].rate / base_rate, med[c].rate / base_rate / counts[c]);
      std::printf("\n");
    }
  }
  char scene_line[200];
  std::snprintf(scene_line, sizeof scene_line, "%zu spheres of %.3g mm; %s blades; %.4g rpm; %s", sim.particles.size(), o.diameter_mm,
                geom.blade == BladeShape::flat ? "flat" : "retreat-curve", geom.rpm, sizeof(T) == 8 ? "double" : "float");
  write_text_file(o.csv, scaling_csv(o, sim.particles.size(), counts, med, runs, base_rate, scene_line));
  std::printf("table written to %s\n", o.csv.c_str());
  std::printf("particle-steps/s: %.6g\n", med.back().rate);
  return 0;
}

// The [contact] parameter of the agitated bed's table named `key` ("" if none).
const BedParam* contact_param(const std::string& key) {
  for (const auto& p : bed_params())
    if (p.section == "contact" && p.key == key) return &p;
  return nullptr;
}

// --contact KEY=VALUE: a known key, a number in its range.
CLI::Validator contact_validator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const auto eq = text.find('=');
        const BedParam* p = eq == std::string::npos ? nullptr : contact_param(text.substr(0, eq));
        if (!p) {
          std::string keys;
          for (const auto& q : bed_params())
            if (q.section == "contact") keys += (keys.empty() ? "" : ", ") + q.key;
          return fmt::format("'{}' is not KEY=VALUE with KEY one of {}", text, keys);
        }
        const std::string why = number_text_violation(text.substr(eq + 1), p->rule());
        return why.empty() ? why : p->key + " = " + why;
      },
      "KEY=VALUE");
}

// The spec's contact parameters with the --contact values.
HareContacts bench_contacts(const std::vector<std::string>& given) {
  BedConfig c;
  for (const std::string& kv : given) {
    const auto eq = kv.find('=');
    const BedParam* p = contact_param(kv.substr(0, eq));
    p->ref(c) = *parse_number(kv.substr(eq + 1)) * p->scale;
  }
  return c.contacts;
}

void add_flags(CLI::App& app, Options& o) {
  app.add_option("--preset", o.preset, "scene: reference (spec, retreat-curve) or liggghts-anchor (flat blades, 13,500 spheres)")
      ->check(CLI::IsMember({"reference", "liggghts-anchor"}))
      ->capture_default_str();
  app.add_option("--blade", o.blade, "blade shape: retreat or flat (default: the preset's)")->check(CLI::IsMember({"retreat", "flat"}));
  // Geometry flags override the preset's value only when given.
  const NumberRule length_mm{0, 500, false, false, "mm"}, positive_mm{0, 500, false, true, "mm"};
  add_number(app, "--hub-radius-mm", o.hub_mm, "hub radius [mm] (0: no hub)", length_mm);
  add_number(app, "--root-radius-mm", o.root_mm, "blade root radius [mm]", length_mm);
  add_number(app, "--tip-radius-mm", o.tip_mm, "blade tip radius [mm]", positive_mm);
  add_number(app, "--blade-bottom-mm", o.bottom_mm, "blade bottom height = base clearance [mm]", length_mm);
  add_number(app, "--blade-top-mm", o.top_mm, "blade top height [mm]", positive_mm);
  add_number(app, "--blade-thickness-mm", o.thickness_mm, "blade thickness [mm]", NumberRule{0, 50, false, true, "mm"});
  add_number(app, "--tip-angle-deg", o.sweep_deg, "retreat-curve angle to the radius at the tip [deg]",
             NumberRule{0, 79, false, false, "deg"});
  add_number(app, "--shaft-radius-mm", o.shaft_mm, "shaft radius [mm]", NumberRule{0, 100, false, true, "mm"});
  add_number(app, "--shaft-bottom-mm", o.shaft_bottom_mm, "shaft bottom height [mm]", length_mm);
  add_number(app, "--particles", o.particles, "number of spheres (13600; e.g. 100000)", NumberRule{1, 5e6, true, false, ""});
  add_number(app, "--diameter-mm", o.diameter_mm, "sphere diameter, monodisperse [mm]", NumberRule{0.1, 50, false, false, "mm"})
      ->capture_default_str();
  add_number(app, "--rpm", o.rpm, "impeller speed [rev/min]", NumberRule{0, 2000, false, true, "rev/min"})->capture_default_str();
  add_number(app, "--dt", o.dt_s, "time step [s]", NumberRule{0, 1e-2, false, true, "s"})->capture_default_str();
  add_number(app, "--skin-mm", o.skin_mm, "neighbour-list skin [mm] (default 0.1 d)", NumberRule{0, 100, false, true, "mm"});
  add_number(app, "--near-shell", o.near_shell, "near-list shell as a fraction of the skin [-] (default 0.1)",
             NumberRule{1e-6, 1, false, false, ""});
  add_number(app, "--threads", o.threads, "run only this thread count (default: 1..nproc)", NumberRule{1, 256, true, false, ""});
  add_number(app, "--repeats", o.repeats,
             "timed runs per thread count, the counts interleaved run by run; figures, CSV and the last line are their medians",
             NumberRule{1, 1000, true, false, ""})
      ->capture_default_str();
  add_number(app, "--steps", o.steps, "timed steps per thread count", NumberRule{1, 1e8, true, false, ""})->capture_default_str();
  add_number(app, "--stir-time", o.stir_time_s, "stirring before timing [s]", NumberRule{0, 100, false, false, "s"})->capture_default_str();
  add_number(app, "--settle-max", o.settle_max_s, "longest settling [s]", NumberRule{0, 100, false, true, "s"})->capture_default_str();
  app.add_option("--precision", o.precision, "floating point: double or float")
      ->check(CLI::IsMember({"double", "float"}))
      ->capture_default_str();
  app.add_option("--vessel", o.vessel,
                 "whole, or half: the half x >= 0 with half of --particles, periodic across half a turn (the torque printed is the "
                 "half's)")
      ->check(CLI::IsMember({"whole", "half"}))
      ->capture_default_str();
  app.add_option("--csv", o.csv, "thread-scaling table (CSV) path")->check(non_empty_path())->capture_default_str();
  add_number(app, "--seed", o.seed, "lattice jitter seed", NumberRule{0, 4e9, true, false, ""})->capture_default_str();
  app.add_option("--state", o.state_path, "HDF5 cache of the stirred state: loaded if it matches the inputs, else written")
      ->check(non_empty_path());
  app.add_option("--contact", o.contact,
                 "contact parameter KEY=VALUE as in the agitated bed's [contact] section, e.g. sliding_friction=0.4 (repeatable; "
                 "default: the spec's)")
      ->check(contact_validator());
}

// The preset's geometry with the flags given over it.
MixerGeometry geometry_of(const Options& o) {
  MixerGeometry g = o.preset == "liggghts-anchor" ? MixerGeometry::liggghts_anchor() : MixerGeometry::reference();
  if (!o.blade.empty()) {
    g.blade = o.blade == "flat" ? BladeShape::flat : BladeShape::retreat_curve;
    if (g.blade == BladeShape::flat) g.tip_angle_deg = 0;
    else if (g.tip_angle_deg == 0) g.tip_angle_deg = 30;
  }
  auto mm = [](double v, double& dst) {
    if (v >= 0) dst = v * 1e-3;
  };
  mm(o.hub_mm, g.hub_radius_m);
  mm(o.root_mm, g.blade_root_radius_m);
  mm(o.tip_mm, g.tip_radius_m);
  mm(o.bottom_mm, g.blade_bottom_m);
  mm(o.top_mm, g.blade_top_m);
  mm(o.thickness_mm, g.blade_thickness_m);
  mm(o.shaft_mm, g.shaft_radius_m);
  mm(o.shaft_bottom_mm, g.shaft_bottom_m);
  if (o.sweep_deg >= 0) g.tip_angle_deg = o.sweep_deg;
  g.rpm = o.rpm;
  return g;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_mixer: engine speed on the stirred agitated bed (settle, stir, time)"};
  Options o;
  add_flags(app, o);
  bool overwrite = false;
  app.add_flag("--overwrite", overwrite, "replace an existing --csv or --state file that this program did not write");
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  try {
    // Both outputs are checked before the minutes of settling and stirring.
    check_output_path(
        "--csv", o.csv, [](const std::string& p) { return text_starts_with(p, "threads,steps,particles,"); }, overwrite);
    check_distinct_files({{"--state", o.state_path}, {"--csv", o.csv}});
    if (!o.state_path.empty())
      check_output_path(
          "--state", o.state_path, [](const std::string& p) { return stored_scene_key(p).rfind("bench_mixer ", 0) == 0; }, overwrite);
    if (o.preset == "liggghts-anchor" && app.count("--particles") == 0) o.particles = 13500;
    const MixerGeometry g = geometry_of(o);
    const MixerScene scene = bench_scene(o, g, bench_contacts(o.contact));
    return o.precision == "float" ? run<float>(o, scene) : run<double>(o, scene);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_mixer: error: %s\n", e.what());
    return exit_code_of(e);
  }
}
