#pragma once
// The trade study's table (host/bed_study.hpp): each variant's answers
// against the reference's, read back from the run files. Errors are
// relative to the reference: W(I=1) of every measurement system both have
// (largest and mean), the largest cell tau_D of the headline system
// (theta_sec 25 deg, n_d 3, or the nearest), the cell-by-cell tau_D and
// strain per revolution of that system (RMS over the reference's non-empty
// cells), the mean torque; beside them what the variant cost.
#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "run_file_reader.hpp"
#include "text_file.hpp"

namespace mixstress {

struct BedStudyRow {
  std::string name, start;  // start: "steady state" (the common one) or "own spin-up"
  double W_headline_percent = 0, W_max_rel = 0, W_mean_rel = 0;
  double tau_max_Pa = 0, tau_max_rel = 0, tau_rms_rel = 0, strain_rms_rel = 0;
  double torque_Nm = 0, torque_rel = 0, height_mm = 0, overlap_over_radius = 0;
  double wall_s_per_rev = 0, particle_steps_per_s = 0;
};

namespace detail {
inline double rel(double v, double ref) { return ref != 0 ? std::abs(v - ref) / std::abs(ref) : (v == 0 ? 0.0 : INFINITY); }
inline double rms_rel(const std::vector<double>& v, const std::vector<double>& ref, const std::vector<double>& weight) {
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < ref.size() && k < v.size(); ++k)
    if (weight[k] > 0 && ref[k] != 0) {
      sum += std::pow((v[k] - ref[k]) / ref[k], 2);
      ++n;
    }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}
}  // namespace detail

// The row of the variant whose run file is `path`, against the reference's run file.
inline BedStudyRow bed_study_row(const std::string& name, bool from_steady_state, const std::string& path, const std::string& reference) {
  const RunFileReader v(path), r(reference);
  const auto vm = v.measurement(), rm = r.measurement();
  if (vm.empty() || rm.empty()) throw InputError(fmt::format("study: {} or {} holds no measurement", path, reference));
  BedStudyRow row{name, from_steady_state ? "steady state" : "own spin-up"};
  int matched = 0;
  for (const SystemResult& a : vm)
    for (const SystemResult& b : rm)
      if (a.system.sector_deg == b.system.sector_deg && a.system.divisions == b.system.divisions) {
        const double e = detail::rel(a.W_one_revolution_percent, b.W_one_revolution_percent);
        row.W_max_rel = std::max(row.W_max_rel, e);
        row.W_mean_rel += e;
        ++matched;
      }
  row.W_mean_rel = matched > 0 ? row.W_mean_rel / matched : NAN;
  const SystemResult &a = vm[headline_system(vm)], &b = rm[headline_system(rm)];
  row.W_headline_percent = a.W_one_revolution_percent;
  const auto largest = [](const SystemResult& m) {
    double x = 0;
    for (std::size_t k = 0; k < m.cells(); ++k)
      if (m.cell_particles_mean[k] > 0) x = std::max(x, m.cell_tau_D_Pa[k]);
    return x;
  };
  row.tau_max_Pa = largest(a);
  row.tau_max_rel = detail::rel(row.tau_max_Pa, largest(b));
  row.tau_rms_rel = detail::rms_rel(a.cell_tau_D_Pa, b.cell_tau_D_Pa, b.cell_particles_mean);
  row.strain_rms_rel = detail::rms_rel(a.cell_strain_per_rev, b.cell_strain_per_rev, b.cell_particles_mean);
  const h5::File& f = v.file();
  row.torque_Nm = f.read_scalar<double>("results/mean_impeller_torque_z_Nm");
  row.torque_rel = detail::rel(row.torque_Nm, r.file().read_scalar<double>("results/mean_impeller_torque_z_Nm"));
  row.height_mm = 1e3 * f.read_scalar<double>("results/settled_bed_height_m");
  row.overlap_over_radius = f.read_scalar<double>("results/largest_overlap_over_smallest_radius");
  std::vector<double> wall(3, 0.0);
  if (f.has("results/phase_wall_s")) f.read("results/phase_wall_s", wall.data(), 3);
  const double measured_s = f.read_scalar<double>("results/end_time_s") - f.read_scalar<double>("results/measure_start_time_s");
  const double revs = measured_s * v.config().geometry.rpm / 60, steps = measured_s / f.read_scalar<double>("results/dt_s");
  row.wall_s_per_rev = revs > 0 ? wall[2] / revs : NAN;
  row.particle_steps_per_s = wall[2] > 0 ? double(v.particle_count()) * steps / wall[2] : NAN;
  return row;
}

inline constexpr const char* kStudyCsvHeader =
    "variant,start,W_I1_headline_percent,W_max_rel_err,W_mean_rel_err,tau_D_max_Pa,tau_D_max_rel_err,tau_D_cells_rms_rel_err,"
    "strain_cells_rms_rel_err,torque_Nm,torque_rel_err,settled_height_mm,largest_overlap_over_radius,wall_s_per_rev,particle_steps_per_s\n";

inline std::string bed_study_csv(const std::vector<BedStudyRow>& rows) {
  std::string s = kStudyCsvHeader;
  for (const auto& r : rows)
    s += fmt::format("{},{},{:.6g},{:.4g},{:.4g},{:.6g},{:.4g},{:.4g},{:.4g},{:.6g},{:.4g},{:.4g},{:.4g},{:.4g},{:.4g}\n", r.name, r.start,
                     r.W_headline_percent, r.W_max_rel, r.W_mean_rel, r.tau_max_Pa, r.tau_max_rel, r.tau_rms_rel, r.strain_rms_rel,
                     r.torque_Nm, r.torque_rel, r.height_mm, r.overlap_over_radius, r.wall_s_per_rev, r.particle_steps_per_s);
  return s;
}

inline std::string bed_study_markdown(const std::vector<BedStudyRow>& rows, const std::vector<std::string>& changes) {
  std::string s =
      "| variant | changes | starts from | W(I=1) [%] | W err max / mean | tau_D max [Pa] (err) | tau_D cells RMS err | strain cells RMS "
      "err | torque [N m] (err) | bed height [mm] | overlap / r | wall s / rev | particle-steps/s |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const BedStudyRow& r = rows[k];
    const auto pct = [](double x) { return std::isfinite(x) ? fmt::format("{:.2f} %", 100 * x) : std::string("-"); };
    s += fmt::format("| {} | {} | {} | {:.4g} | {} / {} | {:.4g} ({}) | {} | {} | {:.4g} ({}) | {:.3g} | {:.3g} | {:.4g} | {:.3g} |\n",
                     r.name, k < changes.size() && !changes[k].empty() ? changes[k] : "-", r.start, r.W_headline_percent, pct(r.W_max_rel),
                     pct(r.W_mean_rel), r.tau_max_Pa, pct(r.tau_max_rel), pct(r.tau_rms_rel), pct(r.strain_rms_rel), r.torque_Nm,
                     pct(r.torque_rel), r.height_mm, r.overlap_over_radius, r.wall_s_per_rev, r.particle_steps_per_s);
  }
  return s;
}

}  // namespace mixstress
