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
#include "pictures.hpp"
#include "plots.hpp"

namespace mixstress::render {

namespace fs = std::filesystem;

namespace {

// Columns of a CSV file by header name.
std::map<std::string, std::vector<double>> read_csv(const std::string& path, const std::vector<std::string>& needed) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open CSV file " + path);
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + " is empty");
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) names.push_back(c);
  }
  for (const auto& n : needed)
    if (std::find(names.begin(), names.end(), n) == names.end()) throw InputError(path + ": no column '" + n + "' in the header");
  std::map<std::string, std::vector<double>> cols;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::size_t i = 0;
    for (std::string c; std::getline(ss, c, ','); ++i) {
      if (i >= names.size()) break;
      try {
        cols[names[i]].push_back(c.empty() ? std::nan("") : std::stod(c));  // an empty field is a missing value
      } catch (const std::exception&) {
        throw InputError(fmt::format("{}: row {}, column '{}': '{}' is not a number", path, row, names[i], c));
      }
    }
  }
  if (cols.empty()) throw InputError(path + " has a header but no rows");
  return cols;
}

const SystemResult& system_at(const std::vector<SystemResult>& ms, int system, const std::string& path) {
  if (ms.empty()) throw InputError(path + " has no /measurement data");
  if (system < 0 || std::size_t(system) >= ms.size())
    throw InputError(fmt::format("measurement system {} out of range [0, {}] of {}", system, ms.size() - 1, path));
  return ms[std::size_t(system)];
}

}  // namespace

std::vector<std::string> cell_map_pictures(const RunData& run, int system, const PictureSettings& s, const std::string& dir) {
  const auto ms = run.measurement();
  std::vector<std::string> out;
  fs::create_directories(dir);
  const int first = system < 0 ? 0 : system, last = system < 0 ? int(ms.size()) - 1 : system;
  if (system >= 0) system_at(ms, system, run.path());
  if (ms.empty()) throw InputError(run.path() + " has no /measurement data");
  for (int k = first; k <= last; ++k) {
    for (auto [q, name] : {std::pair{CellQuantity::tau_D, "tau_D"}, {CellQuantity::strain_per_rev, "strain"}}) {
      const std::string p = (fs::path(dir) / fmt::format("cells_{}_system_{:02d}.png", name, k)).string();
      write_cell_map(ms[std::size_t(k)], k, q, s.width_px, s.height_px, p);
      out.push_back(p);
    }
  }
  return out;
}

void torque_plot(const RunData& run, const PictureSettings& s, const std::string& path) {
  const RunSeries ts = run.series();
  if (ts.time_s.empty()) throw InputError(run.path() + ": the time series is empty");
  PlotSeries spin{"spin-up", {}, {}, 0.6, 0.6, 0.6}, meas{"measurement", {}, {}, 0.1, 0.3, 0.8};
  for (std::size_t i = 0; i < ts.time_s.size(); ++i) {
    PlotSeries& p = (!ts.phase.empty() && ts.phase[i] >= 1) ? meas : spin;
    p.x.push_back(ts.time_s[i]);
    p.y.push_back(ts.torque_z_Nm[i]);
  }
  PlotSpec spec;
  spec.title = "Impeller torque";
  spec.x_title = "time [s]";
  spec.y_title = "impeller torque T_z [N m]";
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  if (!spin.x.empty()) spec.series.push_back(spin);
  if (!meas.x.empty()) spec.series.push_back(meas);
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
  spec.title = fmt::format("tau_D in cell {} of system {:02d} ({:.3g} deg sector, {}x{} cells) against the impeller angle", cell, system,
                           m.system.sector_deg, m.system.divisions, m.system.divisions);
  spec.x_title = "impeller angle (blade 1) at the middle of the interval [deg]";
  spec.y_title = "tau_D [Pa]";
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  spec.series = {line, p};
  write_plot(spec, path);
}

static void w_vs_np(std::map<std::string, PlotSeries> groups, const std::string& title, const PictureSettings& s, const std::string& path) {
  static const double colours[][3] = {{0.1, 0.3, 0.8}, {0.8, 0.2, 0.1}, {0.1, 0.6, 0.2}, {0.6, 0.2, 0.7}, {0.9, 0.6, 0.0}};
  PlotSpec spec;
  spec.title = title;
  spec.x_title = "N_p,ave: mean particles per measurement cell [-]";
  spec.y_title = "W(I=1) [%]";
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  spec.log_x = true;
  int c = 0;
  for (auto& [name, p] : groups) {
    p.name = name;
    p.points = true;
    p.r = colours[c % 5][0];
    p.g = colours[c % 5][1];
    p.b = colours[c % 5][2];
    ++c;
    spec.series.push_back(p);
  }
  for (const auto& p : spec.series)
    for (double x : p.x)
      if (!(x > 0)) spec.log_x = false;
  write_plot(spec, path);
}

void w_vs_np_plot_from_run(const RunData& run, const PictureSettings& s, const std::string& path) {
  const auto ms = run.measurement();
  if (ms.empty()) throw InputError(run.path() + " has no /measurement data");
  std::map<std::string, PlotSeries> g;
  for (const auto& m : ms) {
    PlotSeries& p = g[fmt::format("{:.3g} deg sector", m.system.sector_deg)];
    p.x.push_back(m.particles_per_cell_mean);
    p.y.push_back(m.W_one_revolution_percent);
  }
  w_vs_np(g,
          fmt::format("W(I=1) against particles per cell: {} measurement systems of one run (d_med {:.3g} mm)", ms.size(),
                      run.config().sizes.median_diameter_m * 1e3),
          s, path);
}

void w_vs_np_plot_from_csv(const std::string& csv, const PictureSettings& s, const std::string& path) {
  auto cols = read_csv(csv, {"d_med_mm", "sector_deg", "divisions", "W_I1_percent", "Np_ave"});
  std::map<std::string, PlotSeries> g;
  for (std::size_t i = 0; i < cols["Np_ave"].size(); ++i) {
    PlotSeries& p = g[fmt::format("d_med {:.3g} mm", cols["d_med_mm"][i])];
    p.x.push_back(cols["Np_ave"][i]);
    p.y.push_back(cols["W_I1_percent"][i]);
  }
  w_vs_np(g, "W(I=1) against particles per cell (sweep " + fs::path(csv).filename().string() + ")", s, path);
}

void thread_scaling_plot(const std::string& csv, const PictureSettings& s, const std::string& path) {
  auto cols = read_csv(csv, {"threads", "speedup", "efficiency"});
  PlotSeries speed{"speed-up", cols["threads"], cols["speedup"], 0.1, 0.3, 0.8};
  PlotSeries ideal{"ideal speed-up", cols["threads"], cols["threads"], 0.6, 0.6, 0.6};
  PlotSeries eff{"parallel efficiency (right axis)", cols["threads"], cols["efficiency"], 0.8, 0.2, 0.1};
  eff.right_axis = true;
  PlotSpec spec;
  spec.title = "Thread scaling (" + fs::path(csv).filename().string() + ")";
  spec.x_title = "threads";
  spec.y_title = "speed-up over 1 thread [-]";
  spec.y_right_title = "parallel efficiency [-]";
  spec.y_right_min = 0;
  spec.y_right_max = 1.1;
  spec.y_min = 0;
  spec.y_max = 1.05 * *std::max_element(cols["threads"].begin(), cols["threads"].end());
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  spec.series = {ideal, speed, eff};
  write_plot(spec, path);
}

}  // namespace mixstress::render
