// The agitated-bed run report (run_report.hpp): the answer first, then the
// run, the scene, the bed's pictures and the provenance.
#include "run_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "host/bed_checks.hpp"
#include "host/measurement_file.hpp"
#include "host/time_step_policy.hpp"
#include "host/text_file.hpp"
#include "html_page.hpp"
#include "pictures.hpp"

namespace mixstress::render {

namespace fs = std::filesystem;

namespace {

std::string num(double v, int digits = 4) { return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : "-"; }

struct ReportContext {
  const RunData& run;
  const h5::File& f;
  std::vector<SystemResult> systems;
  double phi_beta = 0;
  std::vector<std::string> pictures;  // this run's, as drawn (other files in their folder are not linked)
  fs::path page_dir;

  double scalar(const std::string& name, double fallback = std::nan("")) const {
    return f.has(name) ? f.read_scalar<double>(name) : fallback;
  }
  std::string text(const std::string& name) const { return f.has(name) ? f.read_string(name) : std::string(); }
  // The link to the drawn picture whose file name is `name` (or begins
  // with it, for a prefix ending in '_'), relative to the page; false if
  // none was drawn. (Lexically: a folder reached through a symbolic link
  // keeps the path it was given by.)
  bool picture(const std::string& name, std::string& src) const {
    for (const auto& p : pictures) {
      const std::string file = fs::path(p).filename().string();
      if (file == name || (name.back() == '_' && file.rfind(name, 0) == 0)) {
        src = fs::absolute(p).lexically_normal().lexically_relative(page_dir).generic_string();
        return true;
      }
    }
    return false;
  }
  void figures(HtmlPage& page, const std::vector<std::pair<std::string, std::string>>& named, int width_px = 480) const {
    std::vector<HtmlPage::Figure> figs;
    for (const auto& [name, caption] : named)
      if (std::string src; picture(name, src)) figs.push_back({src, caption});
    page.figures(figs, width_px);
  }
};

std::string system_name(const MeasurementSystem& m) { return fmt::format("theta_sec = {:g} deg, n_d = {}", m.sector_deg, m.divisions); }

std::pair<double, double> origin_range(const SystemResult& m) {
  if (m.W_by_origin_percent.empty()) return {m.W_one_revolution_percent, m.W_one_revolution_percent};
  const auto [lo, hi] = std::minmax_element(m.W_by_origin_percent.begin(), m.W_by_origin_percent.end());
  return {*lo, *hi};
}

void answer_section(HtmlPage& page, const ReportContext& c) {
  page.heading("The answer: attrition per revolution");
  if (c.systems.empty()) {
    page.paragraph("This run holds no measurement (it stopped before the measured revolutions began).", "warning");
    return;
  }
  const SystemResult& h = c.systems[headline_system(c.systems)];
  const auto [lo, hi] = origin_range(h);
  page.paragraph(fmt::format("W(I=1) = {} % of the bed mass per revolution at {} (counted from any of the {} interval origins it lies in "
                             "{}-{} %); after 10 revolutions {} %, after 100 revolutions {} %.",
                             num(h.W_one_revolution_percent), system_name(h.system), h.W_by_origin_percent.size(), num(lo), num(hi),
                             num(h.W_one_revolution_percent * std::pow(10.0, c.phi_beta)),
                             num(h.W_one_revolution_percent * std::pow(100.0, c.phi_beta))),
                 "answer");
  std::vector<std::vector<std::string>> rows;
  for (const auto& m : c.systems) {
    const auto [a, b] = origin_range(m);
    const int hot = hottest_cell(m);
    rows.push_back({system_name(m.system), num(m.particles_per_cell_mean), num(m.W_one_revolution_percent),
                    num(m.W_one_revolution_percent * std::pow(10.0, c.phi_beta)),
                    num(m.W_one_revolution_percent * std::pow(100.0, c.phi_beta)), num(a) + " - " + num(b),
                    num(m.cell_tau_D_Pa[std::size_t(hot - 1)]), std::to_string(hot)});
  }
  page.table({"measurement system", "N_p,ave [particles per cell]", "W(I=1) [%]", "W(I=10) [%]", "W(I=100) [%]",
              "W(I=1) over the origins [%]", "largest cell tau_D [Pa]", "in cell"},
             rows, fmt::format("W(I) = W(I=1) I^(phi beta), phi beta = {:.4g}; cells numbered as on the maps", c.phi_beta));
  c.figures(page, {{"W_vs_revolutions.png", "W against the number of revolutions"},
                   {"W_vs_Np.png", "W(I=1) against the mean particles per cell"},
                   {"torque.png", "Impeller torque: spin-up and measurement"}});
  c.figures(page, {{"tau_D_vs_angle_", fmt::format("tau_D of the hottest cell of {} against the impeller angle", system_name(h.system))}});
}

void estimator_section(HtmlPage& page, const ReportContext& c) {
  const auto rows_in = read_estimators(c.f);
  if (rows_in.empty() || c.systems.empty()) return;
  const std::size_t h = headline_system(c.systems);
  page.heading("The modelling choices the method leaves open", 3);
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : rows_in)
    if (h < r.W_percent.size())
      rows.push_back({r.name, num(r.interval_deg), num(r.W_percent[h]), num(r.cell_tau_D_max_Pa[h]), num(r.cell_strain_per_rev_mean[h])});
  page.table({"estimator", "interval [deg]", "W(I=1) [%]", "largest cell tau_D [Pa]", "mean cell strain per revolution [-]"}, rows,
             "At " + system_name(c.systems[h].system) + ", every reading from the same run (docs/measurement.md)");
}

void cell_map_section(HtmlPage& page, const ReportContext& c) {
  if (c.systems.empty()) return;
  page.heading("Where the stress is: the measurement cells", 3);
  page.paragraph(
      "Each map is the lab-frame sector (r across, z up) divided into n_d x n_d cells; the number in a cell is its time-averaged "
      "value through the measured revolutions.");
  for (const auto& m : c.systems) {
    const std::string l = system_label(m.system);
    c.figures(page,
              {{"cells_tau_D_" + l + ".png", system_name(m.system) + ": tau_D [Pa]"},
               {"cells_strain_" + l + ".png", system_name(m.system) + ": strain per revolution"}},
              420);
  }
}

void run_section(HtmlPage& page, const ReportContext& c) {
  page.heading("The run");
  const std::string stopped = c.text("results/stopped_by");
  if (!stopped.empty()) page.paragraph("The run stopped: " + stopped + ". The results are of what was computed until then.", "warning");
  const double steady = c.scalar("results/steady_state_revolution");
  double start = c.scalar("results/measure_start_time_s"), end = c.scalar("results/end_time_s");
  if (!std::isfinite(start) || !std::isfinite(end)) {  // an older run file: from its time series (to a sampling interval)
    const RunSeries ts = c.run.series();
    for (std::size_t i = 0; i < ts.time_s.size() && !std::isfinite(start); ++i)
      if (i < ts.phase.size() && ts.phase[i] >= 1) start = ts.time_s[i];
    if (!ts.time_s.empty()) end = ts.time_s.back();
  }
  std::vector<double> wall(3, std::nan(""));
  if (c.f.has("results/phase_wall_s") && c.f.rows("results/phase_wall_s") == 3) c.f.read("results/phase_wall_s", wall.data(), 3);
  const bool reused = c.scalar("results/settled_bed_reused", 0) != 0;
  const double rpm = c.run.config().geometry.rpm;
  page.table({"phase", "simulated time [s]", "revolutions", "wall time [s]"},
             {{reused ? "fill and settle (settled bed reused)" : "fill and settle", reused ? "-" : num(c.scalar("results/settle_time_s")),
               "-", num(wall[0])},
              {"spin-up to a steady torque", num(start), num(start * rpm / 60), num(wall[1])},
              {"measurement", num(end - start), num((end - start) * rpm / 60), num(wall[2])},
              {"whole run", "", "", num(c.scalar("provenance/wall_time_s"))}},
             "Wall times across resumes; a run file of an older version has none");
  std::vector<std::string> items;
  items.push_back(steady >= 0
                      ? fmt::format("Steady state (torque of two half revolutions within the tolerance) after {} revolutions.", num(steady))
                      : fmt::format("The steady state was NOT reached: measured from the spin-up cap at {} revolutions.", num(-steady)));
  items.push_back(fmt::format("Mean impeller torque while measured: {} N m.", num(c.scalar("results/mean_impeller_torque_z_Nm"))));
  items.push_back(fmt::format("Particles lost: {}.", num(c.scalar("results/particles_lost", 0))));
  items.push_back(fmt::format("Largest overlap while stirred: {} m, {} of the smallest radius.", num(c.scalar("results/largest_overlap_m")),
                              num(c.scalar("results/largest_overlap_over_smallest_radius"))));
  items.push_back(
      fmt::format("Time step {} s, {} of the contact time.", num(c.scalar("results/dt_s")), num(c.scalar("results/dt_over_tc"))));
  items.push_back(fmt::format("The measurement cost {:.1f} % of a step.", 100 * c.scalar("results/measurement_cost_fraction_of_step", 0)));
  items.push_back(fmt::format("Snapshots: {}.", c.run.snapshot_count()));
  page.list(items);
}

void scene_section(HtmlPage& page, const ReportContext& c) {
  page.heading("The scene");
  const BedConfig cfg = c.run.config();
  page.list({fmt::format("{:.0f} particles, {} kg; settled bed height {} mm, solid fraction {}.", c.scalar("results/particle_count", 0),
                         num(c.scalar("results/bed_mass_kg")), num(1e3 * c.scalar("results/settled_bed_height_m")),
                         num(c.scalar("results/settled_solid_fraction"), 3)),
             fmt::format("Blade: {}; contact law: {}, tangential {}; particles in {}.", cfg.blade, cfg.contacts.model,
                         cfg.contacts.tangential, cfg.precision)});
  // The inputs' warnings (gaps that pinch, friction that locks; printed
  // before the run, not stored), the time step's place against its limit,
  // then what the run itself warned of.
  std::vector<std::string> warnings = scene_warnings(cfg);
  const double dt_tc = c.scalar("results/dt_over_tc"), limit = SimulationSettings{}.max_dt_fraction;
  if (dt_tc > 0.75 * limit)
    warnings.push_back(
        fmt::format("dt = {:.3g} of the shortest contact time, near the limit {:g} above which a run is refused "
                    "(docs/stability.md)",
                    dt_tc, limit));
  std::istringstream w(c.text("results/warnings"));
  for (std::string line; std::getline(w, line);)
    if (!line.empty()) warnings.push_back(line);
  if (!warnings.empty()) {
    page.paragraph(fmt::format("Warnings ({}):", warnings.size()), "warning");
    page.list(warnings, "warning");
  }
  std::vector<std::vector<std::string>> rows;
  BedConfig copy = cfg;
  for (const auto& p : bed_params())
    if (applies(p, cfg)) rows.push_back({p.section + "." + p.key, num(p.ref(copy) / p.scale, 6), p.unit, p.help});
  for (const auto& o : estimator_options())
    rows.push_back({std::string("measurement.") + o.key, o.value(cfg.measurement.estimator), "", ""});
  page.table({"input (scene-file key)", "value", "unit", "meaning"}, rows, "Every input of the run", "text");
}

void provenance_section(HtmlPage& page, const ReportContext& c, const std::string& run_path) {
  page.heading("Provenance");
  const std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  page.table({}, {{"run file", fs::path(run_path).filename().string()},
                  {"version", c.text("provenance/version")},
                  {"git revision", c.text("provenance/git_revision")},
                  {"build type", c.text("provenance/build_type")},
                  {"threads", num(c.scalar("provenance/threads"))},
                  {"machine", c.f.has("provenance/machine") ? c.text("provenance/machine") : "-"},
                  {"wall time [s]", num(c.scalar("provenance/wall_time_s"))},
                  {"report written", when}});
}

}  // namespace

std::string default_report_path(const std::string& run_path) {
  const fs::path p(run_path);
  return (p.parent_path() / (p.stem().string() + "_report.html")).string();
}

void write_run_report(const std::string& run_path, const std::vector<std::string>& pictures, const std::string& report_path) {
  const RunData run(run_path);
  ReportContext c{run, run.file(), run.measurement(), 0, pictures, fs::absolute(fs::path(report_path)).lexically_normal().parent_path()};
  c.phi_beta = c.scalar("measurement/attrition_exponent_phi_beta", 0);
  HtmlPage page("Agitated bed: " + fs::path(run_path).filename().string());
  if (pictures.empty())
    page.paragraph("No pictures were found for this run (--no-pictures, or they could not be drawn): render_run " + run_path +
                       " --report draws them and this page.",
                   "warning");
  answer_section(page, c);
  estimator_section(page, c);
  if (!pictures.empty()) cell_map_section(page, c);
  run_section(page, c);
  scene_section(page, c);
  page.heading("The bed");
  c.figures(page, {{"mixer_oblique.png", "The bed at the last snapshot"},
                   {"mixer_oblique_cutaway.png", "Cut away: the front half removed"},
                   {"mixer_top.png", "From above"},
                   {"mixer_side_cutaway.png", "From the side, cut away"},
                   {"base_layer.png", "The base layer (centres below one median diameter)"}});
  provenance_section(page, c, run_path);
  write_text_file(report_path, page.str());
}

bool write_run_report_or_warn(const std::string& run_path, const std::vector<std::string>& pictures) {
  try {
    const std::string path = default_report_path(run_path);
    const auto t0 = std::chrono::steady_clock::now();
    write_run_report(run_path, pictures, path);
    std::fprintf(stderr, "report: %s (%.0f kB, %.2f s)\n", path.c_str(), double(fs::file_size(path)) / 1e3,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "report not written (%s); redraw it with render_run %s --report\n", e.what(), run_path.c_str());
    return false;
  }
}

}  // namespace mixstress::render
