#pragma once
// The measurement systems' results as readable tables (stdout of the bed run).
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "measurement_estimators.hpp"

namespace mixstress {

inline std::string measurement_tables(const std::vector<SystemResult>& systems, const AttritionLaw& law, int report_cell) {
  if (systems.empty()) return {};
  std::string s;
  const SystemResult& first = systems.front();
  s += fmt::format("measurement: sectors centred on {:g} deg, cell grids 0..{:.1f} mm high, {} of {} intervals of {:g} deg sampled\n",
                   first.system.centre_deg, first.system.height_m * 1e3, first.sampled_intervals, first.intervals, 360.0 / first.intervals);
  s += fmt::format("attrition per revolution (K_N {:g}, tau_ref {:g} MPa, phi {:g}, beta {:g}; W_I = W_1 I^{:.4f}):\n", law.K_N,
                   law.tau_ref_Pa / 1e6, law.phi, law.beta, law.phi * law.beta);
  s += fmt::format(
      "  (intervals from theta_imp = 0, blade 1's tip on the centre line; origins: W_I=1 summed from each of the {} interval\n"
      "  boundaries instead, least-largest; spread = (largest - least) / W_I=1)\n",
      first.intervals);
  s += "  theta_sec(deg)  n_d  N_p,ave  W_I=1(%)    W_I=10(%)   W_I=100(%)  origins min-max(%)     spread  empty cell-intervals\n";
  for (const auto& r : systems) {
    const auto [lo, hi] = std::minmax_element(r.W_by_origin_percent.begin(), r.W_by_origin_percent.end());
    const bool has = lo != r.W_by_origin_percent.end();
    const double w = r.W_one_revolution_percent;
    s += fmt::format("  {:14g}  {:3d}  {:7.1f}  {:10.4g}  {:10.4g}  {:10.4g}  {:>21}  {:>6}  {}\n", r.system.sector_deg, r.system.divisions,
                     r.particles_per_cell_mean, w, attrition_after(law, w, 10), attrition_after(law, w, 100),
                     has ? fmt::format("{:.4g}-{:.4g}", *lo, *hi) : std::string("-"),
                     has && w > 0 ? fmt::format("{:.1f}%", 100 * (*hi - *lo) / w) : std::string("-"), r.empty_cell_intervals);
  }
  for (const auto& r : systems) {
    const auto re = r.system.r_edges(), ze = r.system.z_edges();
    const int n = r.system.divisions;
    s += fmt::format("cells of {} (cell: r range, z range; time means over the revolution):\n", r.system.name());
    s += "  cell  r(mm)        z(mm)        N_p     tau_D(kPa)  sqrt(J2)(kPa)  strain/rev\n";
    for (int k = 0; k < n * n; ++k)
      s += fmt::format("  {:4d}  {:5.1f}-{:5.1f}  {:5.1f}-{:5.1f}  {:6.1f}  {:10.3f}  {:13.3f}  {:10.4g}\n", k + 1, re[k % n] * 1e3,
                       re[k % n + 1] * 1e3, ze[k / n] * 1e3, ze[k / n + 1] * 1e3, r.cell_particles_mean[k], r.cell_tau_D_Pa[k] / 1e3,
                       r.cell_sqrt_J2_Pa[k] / 1e3, r.cell_strain_per_rev[k]);
  }
  s += fmt::format("tau_D (kPa) of cell {} against impeller angle theta_imp (blade 1 tip from the sector centre line):\n  interval",
                   report_cell);
  for (const auto& r : systems) s += fmt::format("  {:>4g}/{}", r.system.sector_deg, r.system.divisions);
  s += "  <- theta_sec(deg)/n_d; theta_imp(deg) of the first system\n";
  for (int k = 0; k < first.intervals; ++k) {
    s += fmt::format("  {:8d}", k + 1);
    for (const auto& r : systems) {
      const int cells = r.system.divisions * r.system.divisions;
      s += report_cell <= cells ? fmt::format("  {:6.2f}", r.tau_D_Pa[std::size_t(k) * cells + report_cell - 1] / 1e3)
                                : std::string("       -");
    }
    s += fmt::format("  {:6.1f}\n", first.theta_imp_deg[k]);
  }
  return s;
}

// Every estimator's W_I=1, largest cell tau_D and strain per revolution,
// one table each: rows the estimators (the headline first), columns the systems.
inline std::string estimator_tables(const std::vector<EstimatorRow>& rows, const std::vector<SystemResult>& systems) {
  if (rows.empty() || systems.empty()) return {};
  std::string s = fmt::format("estimators (headline: {}, {:g} deg intervals; each other row changes one choice;\n",
                              estimator_name(rows[0].choice), rows[0].interval_deg);
  s += "  docs/measurement.md, estimators):\n";
  auto table = [&](const char* title, auto value) {
    s += fmt::format("  {:<52}", title);
    for (const auto& r : systems) s += fmt::format("  {:>4g}/{:<3d}", r.system.sector_deg, r.system.divisions);
    s += "\n";
    for (const auto& row : rows) {
      s += fmt::format("  {:<52}", row.name);
      for (std::size_t k = 0; k < systems.size() && k < row.W_percent.size(); ++k) s += fmt::format("  {:8.4g}", value(row, k));
      s += "\n";
    }
  };
  table("W_I=1 (%)                  theta_sec(deg)/n_d:", [](const EstimatorRow& r, std::size_t k) { return r.W_percent[k]; });
  table("largest cell tau_D (kPa)", [](const EstimatorRow& r, std::size_t k) { return r.cell_tau_D_max_Pa[k] / 1e3; });
  table("largest cell strain per revolution", [](const EstimatorRow& r, std::size_t k) { return r.cell_strain_per_rev_max[k]; });
  table("mean cell strain per revolution", [](const EstimatorRow& r, std::size_t k) { return r.cell_strain_per_rev_mean[k]; });
  return s;
}

}  // namespace mixstress
