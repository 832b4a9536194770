// rod_box: N rods (sphero-cylinders) of aspect ratio AR poured into a square
// box (host/rod_box.hpp places them), settled under gravity, and the bed
// measured: solid fraction, contacts per rod, orientational order. With
// --bench-steps K, K steps of the settled bed are timed on each --threads
// count (from the same settled state; rod-steps/s and the time per pass).
// --engine spheres runs the same scene (AR 1) in the sphere engine
// (host/simulation.hpp), the reference for the cost of a rod step.
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "host/command_line.hpp"
#include "host/output_check.hpp"
#include "host/rod_box.hpp"
#include "host/rod_simulation.hpp"
#include "host/rod_stress_report.hpp"
#include "host/simulation.hpp"
#include "host/state_file.hpp"
#include "host/text_file.hpp"

using namespace mixstress;

namespace {

using Model = SpringDashpotFriction;

struct Options {
  RodBoxSpec spec;
  double diameter_mm = 3, box_mm = 0;
  double settle_max_s = 1.5, ke_per_rod_J = 1e-10;
  std::vector<int> threads{1};
  std::int64_t bench_steps = 0;
  std::string engine = "rods";
  std::string csv;
  std::string state_path;  // settled-bed cache
  std::int64_t stress_samples = 0, sample_steps = 100;
  double tail_quantile = 0.9;
  RodStressSettings stress;
};

constexpr const char* kCsvHeader =
    "rods,aspect_ratio,engine,diameter_mm,box_mm,friction,restitution,stiffness_N_m,dt_s,settle_s,converged,ke_per_rod_J,"
    "fraction_centroid,fraction_top,height_centroid_mm,height_top_mm,pair_contacts_per_rod,wall_contacts_per_rod,nematic_S,"
    "vertical_P2,threads,bench_steps,rod_steps_per_s,sort_s,neighbour_s,pair_forces_s,gather_walls_kick_s,kick_drift_s\n";

constexpr std::int64_t kCheckSteps = 1000;  // steps between the settling checks

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// What the timers hold in the rod engine (RodSimulation::timers).
constexpr const char* kPassNames[] = {"sort", "neighbour + near lists", "pair forces", "gather + walls + kick", "kick + drift"};

// Everything that determines the settled bed (v2: the rods' skin 0.4 r, a
// different cell grid from v1's state files).
std::string rod_box_state_key(const Options& o) {
  const RodBoxSpec& s = o.spec;
  return fmt::format("rod_box v2 {} rods={} ar={} d={} box={} mu={} e={} k={} rho={} seed={} ke={} settle_max={} check={}", o.engine,
                     s.rods, s.aspect_ratio, s.diameter_m, rod_box_side(s), s.friction, s.restitution, s.stiffness_N_m, s.density_kg_m3,
                     s.seed, o.ke_per_rod_J, o.settle_max_s, kCheckSteps);
}

// The settled bed: loaded from --state if it holds these inputs, else
// poured and settled (and saved there).
template <class Sim>
RodSettleReport settled_bed(Sim& sim, const Options& o, double fill_top_m) {
  const std::string key = rod_box_state_key(o);
  if (!o.state_path.empty() && state_key(o.state_path) == key) {
    load_state(sim, o.state_path, key);
    RodSettleReport st;
    st.time_s = sim.time_s;
    st.ke_per_rod_J = sim.kinetic_energy() / double(sim.particles.size());
    st.converged = st.ke_per_rod_J < o.ke_per_rod_J;
    std::printf("settled bed loaded from %s (t = %.4f s)\n", o.state_path.c_str(), sim.time_s);
    return st;
  }
  if (!o.state_path.empty() && !state_key(o.state_path).empty())
    std::printf("the settled bed in %s is of other inputs: pouring anew\n", o.state_path.c_str());
  sim.prepare();
  const double t_wall = now_s();
  const bool tty = isatty(STDERR_FILENO);
  const RodSettleReport st =
      settle_rod_box<Sim>(sim, fill_top_m, o.ke_per_rod_J, o.settle_max_s, kCheckSteps, [&](const Sim& s, double ke, double rate) {
        std::fprintf(stderr,
                     tty ? "\rsettle: t = %.4f s, KE/rod = %.3g J, %.0f steps/s   " : "settle: t = %.4f s, KE/rod = %.3g J, %.0f steps/s\n",
                     s.time_s, ke, rate);
      });
  if (tty) std::fprintf(stderr, "\n");
  std::printf("settled: %.4f s simulated (%s), KE/rod %.3g J (threshold %.3g J), %.1f s wall\n", st.time_s,
              st.converged ? "below the threshold" : "time cap", st.ke_per_rod_J, o.ke_per_rod_J, now_s() - t_wall);
  if (!o.state_path.empty()) {
    save_state(sim, o.state_path, key);
    std::printf("settled bed saved to %s\n", o.state_path.c_str());
  }
  return st;
}

// The settled bed's internal loads: --stress-samples samples, one every
// --sample-steps steps, from the settled state, and their tables.
void sample_stresses(const RodSimulation<double, Model>& settled, const Options& o) {
  RodSimulation<double, Model> sim = settled;
  RodStressSampler sampler(o.stress);
  RodPointLoads<double> rec;
  const double t0 = now_s();
  for (std::int64_t k = 1; k <= o.stress_samples * o.sample_steps; ++k) {
    const bool due = k % o.sample_steps == 0;
    sim.step(due ? &rec : nullptr);
    if (due) sampler.sample(sim.particles, rec, sim.settings().gravity_m_s2, sim.time_s);
  }
  const RodStressSummary sum = summarize_rod_stresses(sampler, o.tail_quantile);
  std::printf("\n%s", rod_stress_report(sampler, sum, o.tail_quantile).c_str());
  std::printf("  (%lld steps sampled every %lld, %.2f s wall)\n", (long long)(o.stress_samples * o.sample_steps), (long long)o.sample_steps,
              now_s() - t0);
}

template <class Sim>
int run(const Options& o) {
  omp_set_num_threads(*std::max_element(o.threads.begin(), o.threads.end()));
  Sim sim(2);
  const double fill_top_m = build_rod_box(sim, o.spec);
  const double L = rod_box_side(o.spec), n = double(sim.particles.size());
  std::printf("rod_box: %zu %s of AR %.3g (d = %.3g mm, length %.3g mm), box %.4g mm square, fill layer %.4g mm high, %s engine\n",
              sim.particles.size(), o.spec.aspect_ratio > 1 ? "rods" : "spheres", o.spec.aspect_ratio, o.diameter_mm,
              o.spec.rod_length_m() * 1e3, L * 1e3, fill_top_m * 1e3, o.engine.c_str());
  const RodSettleReport st = settled_bed(sim, o, fill_top_m);
  std::printf("contact: k_n = %.4g N/m, e = %.3g, mu = %.3g; dt = %.4g s\n", o.spec.stiffness_N_m, o.spec.restitution, o.spec.friction,
              sim.dt());
  const RodBedMeasures m = measure_rod_bed(sim.particles, L);
  const double pair_per_rod = 2.0 * double(sim.pair_contacts) / n, wall_per_rod = double(wall_contacts(sim)) / n;
  std::printf("bed height: %.4g mm (2 <z_centre>), %.4g mm (highest rod point)\n", m.height_centroid_m * 1e3, m.height_top_m * 1e3);
  std::printf("solid fraction: %.4f (of the height 2 <z_centre>), %.4f (of the highest point)\n", m.fraction_centroid, m.fraction_top);
  std::printf("contacts per rod: %.4f between rods (2 x touching points / N), %.4f with walls\n", pair_per_rod, wall_per_rod);
  if (sim.particles.oriented()) std::printf("order: S = %.4f, <P2(e_z)> = %.4f\n", m.order.nematic_S, m.order.vertical_P2);
  else std::printf("order: none (the sphere engine keeps no orientations; the CSV's S and P2 are those of axes all along z)\n");
  std::ostringstream csv;
  csv << kCsvHeader;
  auto row = [&](int threads, double rate, const KernelTimers& t) {
    csv << sim.particles.size() << ',' << o.spec.aspect_ratio << ',' << o.engine << ',' << o.diameter_mm << ',' << L * 1e3 << ','
        << o.spec.friction << ',' << o.spec.restitution << ',' << o.spec.stiffness_N_m << ',' << sim.dt() << ',' << st.time_s << ','
        << int(st.converged) << ',' << st.ke_per_rod_J << ',' << m.fraction_centroid << ',' << m.fraction_top << ','
        << m.height_centroid_m * 1e3 << ',' << m.height_top_m * 1e3 << ',' << pair_per_rod << ',' << wall_per_rod << ','
        << m.order.nematic_S << ',' << m.order.vertical_P2;
    if (threads > 0) {
      csv << ',' << threads << ',' << o.bench_steps << ',' << rate;
      for (double x : t.seconds) csv << ',' << x;
    } else csv << ",,,,,,,,";
    csv << '\n';
  };
  if (o.bench_steps == 0) row(0, 0, KernelTimers{});
  double first_ke = -1;
  for (int threads : o.threads) {
    if (o.bench_steps == 0) break;
    Sim b = sim;
    omp_set_num_threads(threads);
    b.run(20);  // the copy's buffers grow to their size before timing
    b.timers.reset();
    const std::int64_t neighbour0 = b.neighbor_list().builds, near0 = b.near_list().builds;
    const double t0 = now_s();
    b.run(o.bench_steps);
    const double sec = now_s() - t0, rate = n * double(o.bench_steps) / sec;
    std::printf("\nbench: %d thread%s, %lld steps in %.3f s: %.4g rod-steps/s\n", threads, threads > 1 ? "s" : "", (long long)o.bench_steps,
                sec, rate);
    std::printf("  lists built: neighbour %lld times, near %lld times (and with each neighbour build)\n",
                (long long)(b.neighbor_list().builds - neighbour0), (long long)(b.near_list().builds - near0));
    for (int k = 0; k < static_cast<int>(Kernel::count); ++k)
      std::printf("  %-24s %8.3f s  %5.1f %%\n", kPassNames[k], b.timers.seconds[k], 100 * b.timers.seconds[k] / sec);
    const double ke = b.kinetic_energy();
    if (first_ke >= 0 && ke != first_ke)
      std::printf("  warning: the kinetic energy differs from the first count's (%.17g against %.17g): not bitwise identical\n", ke,
                  first_ke);
    if (first_ke < 0) first_ke = ke;
    row(threads, rate, b.timers);
  }
  if constexpr (std::is_same_v<Sim, RodSimulation<double, Model>>)
    if (o.stress_samples > 0) sample_stresses(sim, o);
  if (!o.csv.empty()) {
    write_text_file(o.csv, csv.str());
    std::printf("results written to %s\n", o.csv.c_str());
  }
  return 0;
}

void add_flags(CLI::App& app, Options& o) {
  add_number(app, "--rods", o.spec.rods, "number of rods", NumberRule{1, 1e6, true, false, ""})->capture_default_str();
  add_number(app, "--aspect-ratio", o.spec.aspect_ratio, "aspect ratio (length with caps) / diameter [-], 1 a sphere",
             NumberRule{1, 50, false, false, ""})
      ->capture_default_str();
  add_number(app, "--diameter-mm", o.diameter_mm, "rod (cap) diameter [mm]", NumberRule{0.1, 50, false, false, "mm"})
      ->capture_default_str();
  add_number(app, "--box-mm", o.box_mm,
             "side of the square box [mm] (default: a bed about as tall as wide at solid fraction 0.55, at least 3 rod lengths)",
             NumberRule{0, 5000, false, true, "mm"});
  add_number(app, "--friction", o.spec.friction, "sliding friction coefficient, rod-rod and rod-wall [-]",
             NumberRule{0, 10, false, false, ""})
      ->capture_default_str();
  add_number(app, "--restitution", o.spec.restitution, "normal restitution coefficient [-]", NumberRule{0, 1, false, true, ""})
      ->capture_default_str();
  add_number(app, "--stiffness-N-m", o.spec.stiffness_N_m, "normal spring stiffness [N/m] (tangential 0.825 x)",
             NumberRule{0, 1e12, false, true, "N/m"})
      ->capture_default_str();
  add_number(app, "--settle-max-s", o.settle_max_s, "longest settling, simulated [s]", NumberRule{0, 100, false, true, "s"})
      ->capture_default_str();
  add_number(app, "--ke-per-rod-J", o.ke_per_rod_J, "settling ends below this kinetic energy per rod [J]",
             NumberRule{0, 1, false, true, "J"})
      ->capture_default_str();
  app.add_option("--threads", o.threads, "thread counts, e.g. 1,2: settling on the largest, each timed with --bench-steps")
      ->delimiter(',')
      ->check(number_validator(NumberRule{1, 256, true, false, ""}))
      ->capture_default_str();
  add_number(app, "--seed", o.spec.seed, "placement seed", NumberRule{0, 4e9, true, false, ""})->capture_default_str();
  add_number(app, "--bench-steps", o.bench_steps, "steps timed after settling per thread count (0: none)",
             NumberRule{0, 1e8, true, false, ""})
      ->capture_default_str();
  app.add_option("--engine", o.engine, "rods (RodSimulation) or spheres (Simulation, --aspect-ratio 1 only)")
      ->check(CLI::IsMember({"rods", "spheres"}))
      ->capture_default_str();
  app.add_option("--csv", o.csv, "results, a row per timed thread count (CSV)")->check(non_empty_path());
  add_number(app, "--stress-samples", o.stress_samples,
             "after the bench, sample the rods' internal loads and stresses this many times (0: none; rods engine)",
             NumberRule{0, 1e7, true, false, ""})
      ->capture_default_str();
  add_number(app, "--sample-steps", o.sample_steps, "steps between stress samples", NumberRule{1, 1e8, true, false, ""})
      ->capture_default_str();
  add_number(app, "--sections", o.stress.sections, "sections along the cylindrical part, odd (the centre-plane one of them)",
             NumberRule{1, 1001, true, false, ""})
      ->capture_default_str();
  add_number(app, "--angles", o.stress.angles, "points around each section's circumference", NumberRule{1, 3600, true, false, ""})
      ->capture_default_str();
  add_number(app, "--weibull-tail-quantile", o.tail_quantile,
             "the Weibull fit takes the rod-samples' largest stresses above this quantile [-]", NumberRule{0, 0.999, false, false, ""})
      ->capture_default_str();
  app.add_option("--state", o.state_path, "HDF5 cache of the settled bed: loaded if it matches the inputs, else written")
      ->check(non_empty_path());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rod_box: rods poured into a box, settled and measured (solid fraction, contacts, order), and timed"};
  Options o;
  add_flags(app, o);
  bool overwrite = false;
  app.add_flag("--overwrite", overwrite, "replace an existing --csv or --state file that this program did not write");
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  try {
    if (o.engine == "spheres" && o.stress_samples > 0)
      throw UsageError("--stress-samples needs --engine rods (the sphere engine keeps no rod loads)");
    o.stress.check();
    if (o.engine == "spheres" && o.spec.aspect_ratio != 1)
      throw UsageError(fmt::format("--engine spheres takes --aspect-ratio 1 only (given {})", o.spec.aspect_ratio));
    if (!o.csv.empty())
      check_output_path(
          "--csv", o.csv, [](const std::string& p) { return text_starts_with(p, "rods,aspect_ratio,engine,"); }, overwrite);
    check_distinct_files({{"--state", o.state_path}, {"--csv", o.csv}});
    if (!o.state_path.empty())
      check_output_path(
          "--state", o.state_path, [](const std::string& p) { return stored_scene_key(p).rfind("rod_box ", 0) == 0; }, overwrite);
    o.spec.diameter_m = o.diameter_mm * 1e-3;
    o.spec.box_m = o.box_mm * 1e-3;
    return o.engine == "spheres" ? run<Simulation<double, Model>>(o) : run<RodSimulation<double, Model>>(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rod_box: error: %s\n", e.what());
    return exit_code_of(e);
  }
}
