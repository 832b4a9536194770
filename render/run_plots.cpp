// The plots and cell maps of a run (declared in pictures.hpp): torque,
// tau_D against the impeller angle, W against N_p,ave, thread scaling.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "cell_map.hpp"
#include "csv_table.hpp"
#include "pictures.hpp"
#include "plots.hpp"

namespace mixstress::render {

namespace fs = std::filesystem;

namespace {

const SystemResult& system_at(const std::vector<SystemResult>& ms, int system, const std::string& path) {
  if (ms.empty()) throw InputError(path + " has no /measurement data");
  if (system < 0 || std::size_t(system) >= ms.size())
    throw InputError(fmt::format("measurement system {} out of range [0, {}] of {}", system, ms.size() - 1, path));
  return ms[std::size_t(system)];
}

}  // namespace

std::string system_label(const MeasurementSystem& m) { return fmt::format("theta{:g}_nd{}", m.sector_deg, m.divisions); }

std::vector<std::string> cell_map_pictures(const RunData& run, int system, const PictureSettings& s, const std::string& dir) {
  const auto ms = run.measurement();
  std::vector<std::string> out;
  fs::create_directories(dir);
  const int first = system < 0 ? 0 : system, last = system < 0 ? int(ms.size()) - 1 : system;
  if (system >= 0) system_at(ms, system, run.path());
  if (ms.empty()) throw InputError(run.path() + " has no /measurement data");
  for (int k = first; k <= last; ++k) {
    for (auto [q, name] : {std::pair{CellQuantity::tau_D, "tau_D"}, {CellQuantity::strain_per_rev, "strain"}}) {
      const std::string p = (fs::path(dir) / fmt::format("cells_{}_{}.png", name, system_label(ms[std::size_t(k)].system))).string();
      write_cell_map(ms[std::size_t(k)], k, q, s.width_px, s.height_px, p);
      out.push_back(p);
    }
  }
  return out;
}

// Centred running mean of y over a window of `width` in x (x ascending).
std::vector<double> running_mean(const std::vector<double>& x, const std::vector<double>& y, double width) {
  std::vector<double> out(y.size());
  std::size_t lo = 0, hi = 0;
  double sum = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    while (hi < y.size() && x[hi] <= x[i] + 0.5 * width) sum += y[hi++];
    while (x[lo] < x[i] - 0.5 * width) sum -= y[lo++];
    out[i] = sum / double(hi - lo);
  }
  return out;
}

void torque_plot(const RunData& run, const PictureSettings& s, const std::string& path) {
  const RunSeries ts = run.series();
  if (ts.time_s.empty()) throw InputError(run.path() + ": the time series is empty");
  PlotSeries spin{"spin-up", {}, {}, 0.65, 0.65, 0.65}, meas{"measurement", {}, {}, 0.55, 0.7, 0.95};
  // The range is the steady signal's: the measured part, or (a run stopped
  // before measuring) all after the first half revolution, so the start-up
  // spike does not squeeze the steady torque into a tenth of the plot.
  double lo = INFINITY, hi = -INFINITY, all_lo = INFINITY;
  const bool measured = std::any_of(ts.phase.begin(), ts.phase.end(), [](double p) { return p >= 1; });
  for (std::size_t i = 0; i < ts.time_s.size(); ++i) {
    const bool in_measurement = !ts.phase.empty() && ts.phase[i] >= 1;
    PlotSeries& p = in_measurement ? meas : spin;
    p.x.push_back(ts.time_s[i]);
    p.y.push_back(ts.torque_z_Nm[i]);
    all_lo = std::min(all_lo, ts.torque_z_Nm[i]);
    if (measured ? in_measurement : (ts.revolution.size() == ts.time_s.size() && ts.revolution[i] >= 0.5)) {
      lo = std::min(lo, ts.torque_z_Nm[i]);
      hi = std::max(hi, std::max(ts.torque_z_Nm[i], 0.0));
    }
  }
  PlotSeries mean{"running mean over half a revolution", ts.time_s, ts.torque_z_Nm, 0.05, 0.15, 0.5};
  if (ts.revolution.size() == ts.time_s.size() && ts.revolution.back() > ts.revolution.front())
    mean.y = running_mean(ts.revolution, ts.torque_z_Nm, 0.5);
  PlotSpec spec;
  spec.title = "Impeller torque";
  spec.x_title = "time [s]";
  spec.y_title = "impeller torque T_z [N m]";
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  if (hi >= lo) {
    const double pad = 0.08 * std::max(hi - lo, 1e-12);
    spec.y_min = lo - pad;
    spec.y_max = hi + 3 * pad;  // room for the legend
    if (all_lo < spec.y_min)
      spec.title += fmt::format(" (axis from the steady part: spin-up values below it, down to {:.3g} N m, are clipped)", all_lo);
  }
  if (!spin.x.empty()) spec.series.push_back(spin);
  if (!meas.x.empty()) spec.series.push_back(meas);
  if (mean.y.size() > 1 && mean.y != ts.torque_z_Nm) spec.series.push_back(mean);
  write_plot(spec, path);
}

int hottest_cell(const SystemResult& m) {
  std::size_t hot = 0;
  double best = -INFINITY;
  for (std::size_t k = 0; k < m.cells(); ++k)
    if (m.cell_particles_mean[k] > 0 && m.cell_tau_D_Pa[k] > best) {
      best = m.cell_tau_D_Pa[k];
      hot = k;
    }
  return int(hot) + 1;
}

void tau_vs_angle_plot(const RunData& run, int system, int cell, const PictureSettings& s, const std::string& path) {
  const auto ms = run.measurement();
  const SystemResult& m = system_at(ms, system, run.path());
  if (cell < 1 || std::size_t(cell) > m.cells())
    throw InputError(fmt::format("cell {} out of range [1, {}] of measurement system {}", cell, m.cells(), system));
  const std::size_t k = std::size_t(cell - 1), nc = m.cells();
  PlotSeries p{fmt::format("cell {}", cell), {}, {}, 0.8, 0.2, 0.1};
  p.points = true;
  for (std::size_t i = 0; i < std::size_t(m.intervals); ++i)
    if (m.empty[i * nc + k] == 0) {
      p.x.push_back(std::fmod(std::fmod(m.theta_imp_deg[i], 360.0) + 360.0, 360.0));
      p.y.push_back(m.tau_D_Pa[i * nc + k]);
    }
  if (p.x.empty()) throw InputError(fmt::format("cell {} of measurement system {} is empty in every interval", cell, system));
  // The line joins the points in angle order (intervals of several
  // revolutions repeat the angles).
  PlotSeries line = p;
  line.points = false;
  line.name = "";
  {
    std::vector<std::pair<double, double>> xy;
    for (std::size_t i = 0; i < p.x.size(); ++i) xy.emplace_back(p.x[i], p.y[i]);
    std::sort(xy.begin(), xy.end());
    for (std::size_t i = 0; i < xy.size(); ++i) {
      line.x[i] = xy[i].first;
      line.y[i] = xy[i].second;
    }
  }
  PlotSpec spec;
  spec.title = fmt::format("tau_D in cell {} (theta_sec = {:.3g} deg, n_d = {}) against the impeller angle", cell, m.system.sector_deg,
                           m.system.divisions);
  spec.x_title = "impeller angle (blade 1) at the middle of the interval [deg]";
  spec.y_title = "tau_D [Pa]";
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  spec.series = {line, p};
  write_plot(spec, path);
}

namespace {

struct WPoint {
  double sector_deg, divisions, Np, W_percent;
  std::string line;  // points with the same key are joined, in N_p order
};

// In the style of the method's figure: log N_p, one marker and colour per
// sector, a line per n_d (and d_med in a sweep).
void w_vs_np(std::vector<WPoint> pts, const std::string& title, const PictureSettings& s, const std::string& path) {
  static const double colours[][3] = {{0.1, 0.3, 0.8}, {0.8, 0.2, 0.1}, {0.1, 0.6, 0.2}, {0.6, 0.2, 0.7}, {0.9, 0.6, 0.0}};
  std::sort(pts.begin(), pts.end(), [](const WPoint& a, const WPoint& b) { return a.Np < b.Np; });
  std::map<double, PlotSeries> sectors;  // by angle, so the colours go in angle order
  std::map<std::string, PlotSeries> lines;
  for (const auto& p : pts) {
    sectors[p.sector_deg].x.push_back(p.Np);
    sectors[p.sector_deg].y.push_back(p.W_percent);
    lines[p.line].x.push_back(p.Np);
    lines[p.line].y.push_back(p.W_percent);
  }
  PlotSpec spec;
  spec.title = title;
  spec.x_title = "N_p,ave: mean particles per measurement cell [-]";
  spec.y_title = "W(I=1) [%]";
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  spec.log_x = std::all_of(pts.begin(), pts.end(), [](const WPoint& p) { return p.Np > 0; });
  int shade = 0;
  for (auto& [key, l] : lines) {
    l.r = l.g = l.b = 0.25 + 0.2 * (shade++ % 3);  // one grey per line, named in the legend
    l.name = "n_d = " + key;
    if (l.x.size() > 1) spec.series.push_back(l);
  }
  int c = 0;
  for (auto& [sector, p] : sectors) {
    p.name = fmt::format("{:.3g} deg sector", sector);
    p.points = true;
    p.marker = c;
    p.r = colours[c % 5][0];
    p.g = colours[c % 5][1];
    p.b = colours[c % 5][2];
    ++c;
    spec.series.push_back(p);
  }
  write_plot(spec, path);
}

}  // namespace

void w_vs_revolutions_plot(const RunData& run, const PictureSettings& s, const std::string& path) {
  static const double colours[][3] = {{0.1, 0.3, 0.8}, {0.8, 0.2, 0.1}, {0.1, 0.6, 0.2}, {0.6, 0.2, 0.7}, {0.9, 0.6, 0.0}};
  const auto ms = run.measurement();
  if (ms.empty()) throw InputError(run.path() + " has no /measurement data");
  const double pb = run.file().read_scalar<double>("measurement/attrition_exponent_phi_beta");
  PlotSpec spec;
  spec.title = fmt::format("Attrition after I revolutions, extrapolated from the measured W(I=1): W(I) = W(I=1) I^{:.3g}", pb);
  spec.x_title = "revolutions I [-]";
  spec.y_title = "W(I) [% of the bed mass]";
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  spec.log_x = true;
  std::map<double, int> sector_colour;
  for (const auto& m : ms) sector_colour.emplace(m.system.sector_deg, int(sector_colour.size()));
  spec.log_y = std::all_of(ms.begin(), ms.end(), [](const SystemResult& m) { return m.W_one_revolution_percent > 0; });
  for (const auto& m : ms) {
    const int c = sector_colour[m.system.sector_deg] % 5;
    PlotSeries p{fmt::format("theta_sec {:g} deg, n_d {}", m.system.sector_deg, m.system.divisions),
                 {},
                 {},
                 colours[c][0],
                 colours[c][1],
                 colours[c][2]};
    for (double i = 1; i <= 1000.0 * (1 + 1e-12); i *= std::pow(10.0, 0.25)) {
      p.x.push_back(i);
      p.y.push_back(m.W_one_revolution_percent * std::pow(i, pb));
    }
    spec.series.push_back(p);  // a line of the law, not measured points
  }
  write_plot(spec, path);
}

void w_vs_np_plot_from_run(const RunData& run, const PictureSettings& s, const std::string& path) {
  const auto ms = run.measurement();
  if (ms.empty()) throw InputError(run.path() + " has no /measurement data");
  std::vector<WPoint> pts;
  for (const auto& m : ms)
    pts.push_back({m.system.sector_deg, double(m.system.divisions), m.particles_per_cell_mean, m.W_one_revolution_percent,
                   std::to_string(m.system.divisions)});
  w_vs_np(pts,
          fmt::format("W(I=1) against particles per cell: {} measurement systems, lines join equal n_d (d_med {:.3g} mm)", ms.size(),
                      run.config().sizes.median_diameter_m * 1e3),
          s, path);
}

void w_vs_np_plot_from_csv(const std::string& csv, const PictureSettings& s, const std::string& path) {
  const CsvTable t = read_csv(csv, {"d_med_mm", "sector_deg", "divisions", "W_I1_percent", "Np_ave"});
  const auto d = t.numbers("d_med_mm"), sector = t.numbers("sector_deg"), nd = t.numbers("divisions"), w = t.numbers("W_I1_percent"),
             np = t.numbers("Np_ave");
  std::vector<WPoint> pts;
  for (std::size_t i = 0; i < np.size(); ++i)
    pts.push_back({sector[i], nd[i], np[i], w[i], fmt::format("{:g} (theta_sec {:g} deg)", nd[i], sector[i])});
  w_vs_np(pts,
          "W(I=1) against particles per cell (sweep " + fs::path(csv).filename().string() + "; lines join the d_med of one sector and n_d)",
          s, path);
}

// Left: the particle-steps/s measured (medians, min-max of the repeats as
// error bars); right: speed-up (and the ideal) and efficiency.
void thread_scaling_plot(const std::string& csv, const PictureSettings& s, const std::string& path) {
  const CsvTable t = read_csv(csv, {"threads", "particle_steps_per_s", "speedup", "efficiency"});
  const auto threads = t.numbers("threads");
  auto millions = [&](const std::string& name) {
    auto v = t.numbers(name);
    for (double& x : v) x *= 1e-6;
    return v;
  };
  for (double n : threads)
    if (!(n >= 1)) throw InputError(fmt::format("{}: threads = {:g}: a thread count is at least 1", csv, n));
  PlotSeries rate{"particle-steps/s (left axis)", threads, millions("particle_steps_per_s"), 0.1, 0.5, 0.2};
  if (t.has("rate_min") && t.has("rate_max")) {
    rate.name = "particle-steps/s (left axis; bars: least and most of the repeats)";
    rate.y_low = millions("rate_min");
    rate.y_high = millions("rate_max");
  }
  PlotSeries speed{"speed-up over 1 thread", threads, t.numbers("speedup"), 0.1, 0.3, 0.8};
  PlotSeries ideal{"ideal speed-up", threads, threads, 0.6, 0.6, 0.6};
  PlotSeries eff{"parallel efficiency", threads, t.numbers("efficiency"), 0.8, 0.2, 0.1};
  rate.markers = speed.markers = eff.markers = true;
  speed.marker = 1;
  eff.marker = 2;
  speed.right_axis = ideal.right_axis = eff.right_axis = true;
  PlotSpec spec;
  const std::string scene = t.has("scene") ? t.columns.at("scene").front() : "",
                    machine = t.has("machine") ? t.columns.at("machine").front() : "";
  spec.title = "Thread scaling: " + (scene.empty() ? fs::path(csv).filename().string() : scene) + (machine.empty() ? "" : " on " + machine);
  spec.x_title = "threads";
  spec.integer_x = true;
  spec.y_title = "particle-steps/s [million]";
  spec.y_right_title = "speed-up, parallel efficiency [-]";
  spec.y_min = 0;
  spec.y_right_min = 0;
  double right_top = *std::max_element(threads.begin(), threads.end());
  for (const auto* v : {&speed.y, &eff.y})
    for (double x : *v)
      if (std::isfinite(x)) right_top = std::max(right_top, x);  // a superlinear speed-up stays on the plot
  spec.y_right_max = 1.15 * std::max(1.0, right_top);
  double top = 0;
  for (const auto* v : {&rate.y, &rate.y_high})
    for (double x : *v)
      if (std::isfinite(x)) top = std::max(top, x);
  if (top > 0) spec.y_max = 1.25 * top;
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  spec.series = {rate, ideal, speed, eff};
  write_plot(spec, path);
}

}  // namespace mixstress::render
