#pragma once
// The published sweep (issue 4): one agitated-bed run per median diameter,
// each evaluating every measurement system; the tables of W_{I=1} per
// (d_med, system), against (d_med, n_d) at one sector angle, and against the
// mean particles per cell N_p,ave.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "run_file_reader.hpp"
#include "text_file.hpp"

namespace mixstress {

struct SweepSystem {
  double sector_deg = 0;
  int divisions = 0;
  double W_I1_percent = 0, Np_ave = 0;
};

struct SweepCase {
  double d_med_mm = 0;
  std::string file;
  std::vector<SweepSystem> systems;
  double wall_s = 0;  // wall time of the run that made the file
  double particles = 0;
};

// Reads a finished case back from its run file; false when there is none with
// these inputs.
inline bool read_sweep_case(const std::string& path, const std::string& run_key, SweepCase& out) {
  if (!std::filesystem::exists(path)) return false;
  const RunFileReader f(path);
  if (f.run_key() != run_key) return false;
  out.file = path;
  out.wall_s = f.wall_time_s();
  out.particles = double(f.particle_count());
  out.systems.clear();
  for (const SystemResult& r : f.measurement())
    out.systems.push_back({r.system.sector_deg, r.system.divisions, r.W_one_revolution_percent, r.particles_per_cell_mean});
  return true;
}

inline constexpr const char* kSweepCsvHeader = "d_med_mm,sector_deg,divisions,W_I1_percent,Np_ave\n";

inline void write_sweep_csv(const std::string& path, const std::vector<SweepCase>& cases) {
  std::string o = kSweepCsvHeader;
  for (const auto& c : cases)
    for (const auto& s : c.systems)
      o += fmt::format("{:g},{:g},{},{:.8g},{:.8g}\n", c.d_med_mm, s.sector_deg, s.divisions, s.W_I1_percent, s.Np_ave);
  write_text_file(path, o);
}

inline std::string sweep_tables(const std::vector<SweepCase>& cases, double table_sector_deg = 25) {
  std::string s;
  for (const auto& c : cases) {
    std::vector<double> sectors;
    std::vector<int> divs;
    for (const auto& x : c.systems) {
      if (std::find(sectors.begin(), sectors.end(), x.sector_deg) == sectors.end()) sectors.push_back(x.sector_deg);
      if (std::find(divs.begin(), divs.end(), x.divisions) == divs.end()) divs.push_back(x.divisions);
    }
    s += fmt::format("W_I=1 (%) for d_med = {:g} mm ({:.0f} particles, run {:.0f} s): rows theta_sec (deg), columns n_d\n      ",
                     c.d_med_mm, c.particles, c.wall_s);
    for (int d : divs) s += fmt::format("  n_d={:<6d}", d);
    s += "\n";
    for (double sec : sectors) {
      s += fmt::format("  {:4g}", sec);
      for (int d : divs)
        for (const auto& x : c.systems)
          if (x.sector_deg == sec && x.divisions == d) s += fmt::format("  {:10.4g}", x.W_I1_percent);
      s += "\n";
    }
  }
  s += fmt::format("W_I=1 (%) at theta_sec = {:g} deg: rows d_med (mm), columns n_d\n", table_sector_deg);
  for (const auto& c : cases) {
    s += fmt::format("  {:4g}", c.d_med_mm);
    for (const auto& x : c.systems)
      if (x.sector_deg == table_sector_deg) s += fmt::format("  n_d={}: {:<10.4g}", x.divisions, x.W_I1_percent);
    s += "\n";
  }
  s += "W_I=1 against N_p,ave (every case and system, by N_p,ave):\n  N_p,ave     W_I=1(%)    d_med(mm)  theta_sec(deg)  n_d\n";
  std::vector<std::pair<const SweepCase*, const SweepSystem*>> all;
  for (const auto& c : cases)
    for (const auto& x : c.systems) all.push_back({&c, &x});
  std::stable_sort(all.begin(), all.end(), [](auto a, auto b) { return a.second->Np_ave < b.second->Np_ave; });
  for (auto [c, x] : all)
    s += fmt::format("  {:9.2f}  {:10.4g}  {:9g}  {:14g}  {:3d}\n", x->Np_ave, x->W_I1_percent, c->d_med_mm, x->sector_deg, x->divisions);
  return s;
}

}  // namespace mixstress
