#pragma once
// /measurement/NN of a run file (layout in docs/measurement.md): written at
// the end of a run, read back by the pictures and the sweep.
#include <fmt/format.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "errors.hpp"
#include "hdf5_file.hpp"
#include "measurement_estimators.hpp"

namespace mixstress {

// A system's per-interval tables (intervals x cells), by dataset name: the
// writer and the reader walk the same list.
template <class R>
auto interval_tables(R& r) {
  using V = decltype(&r.tau_D_Pa);
  return std::array<std::pair<const char*, V>, 7>{{{"tau_D_Pa", &r.tau_D_Pa},
                                                   {"sqrt_J2_Pa", &r.sqrt_J2_Pa},
                                                   {"v_theta_m_s", &r.v_theta_m_s},
                                                   {"strain_rate_1_s", &r.strain_rate_1_s},
                                                   {"strain", &r.strain},
                                                   {"mass_fraction", &r.mass_fraction},
                                                   {"particles", &r.particles}}};
}

// /measurement/NN per system (layout in docs/measurement.md).
inline void write_measurement(h5::File& f, const std::vector<SystemResult>& systems, const AttritionLaw& law) {
  f.group("measurement");
  f.write_scalar<std::int32_t>("measurement/count", static_cast<std::int32_t>(systems.size()));
  f.write_scalar<double>("measurement/attrition_exponent_phi_beta", law.phi * law.beta);
  for (std::size_t k = 0; k < systems.size(); ++k) {
    const SystemResult& r = systems[k];
    const std::string g = fmt::format("measurement/{:02d}", k);
    f.group(g);
    const MeasurementSystem& s = r.system;
    for (auto [name, v] : {std::pair{"sector_deg", s.sector_deg},
                           {"centre_deg", s.centre_deg},
                           {"height_m", s.height_m},
                           {"radius_m", s.radius_m},
                           {"interval_deg", 360.0 / r.intervals},
                           {"W_I1_percent", r.W_one_revolution_percent},
                           {"Np_ave", r.particles_per_cell_mean},
                           {"cell_volume_m3", s.cell_volume_m3()}})
      f.write_scalar<double>(g + "/" + name, v);
    f.write_scalar<std::int32_t>(g + "/divisions", s.divisions);
    f.write_scalar<std::int32_t>(g + "/empty_cell_intervals", r.empty_cell_intervals);
    f.write(g + "/r_edges_m", s.r_edges());
    f.write(g + "/z_edges_m", s.z_edges());
    f.write(g + "/cell_tau_D_Pa", r.cell_tau_D_Pa);
    f.write(g + "/cell_sqrt_J2_Pa", r.cell_sqrt_J2_Pa);
    f.write(g + "/cell_strain_per_rev", r.cell_strain_per_rev);
    f.write(g + "/cell_particles_mean", r.cell_particles_mean);
    f.write(g + "/theta_imp_deg", r.theta_imp_deg);
    f.write(g + "/W_I1_by_origin_percent", r.W_by_origin_percent);
    const std::size_t rows = r.intervals, cols = std::size_t(s.divisions) * s.divisions;
    for (auto [name, v] : interval_tables(r)) f.write(g + "/" + name, v->data(), rows, cols);
    f.write(g + "/empty", r.empty.data(), rows, cols);
  }
}

// The systems written by write_measurement (empty if the file has none).
// Cell edges are not read: they follow from the system's geometry.
inline std::vector<SystemResult> read_measurement(const h5::File& f) {
  std::vector<SystemResult> out;
  if (!f.has("measurement") || !f.has("measurement/count")) return out;
  const int count = f.read_scalar<std::int32_t>("measurement/count");
  for (int k = 0; k < count; ++k) {
    const std::string g = fmt::format("measurement/{:02d}/", k);
    SystemResult r;
    MeasurementSystem& s = r.system;
    s.sector_deg = f.read_scalar<double>(g + "sector_deg");
    s.centre_deg = f.read_scalar<double>(g + "centre_deg");
    s.divisions = f.read_scalar<std::int32_t>(g + "divisions");
    s.height_m = f.read_scalar<double>(g + "height_m");
    s.radius_m = f.read_scalar<double>(g + "radius_m");
    if (s.divisions < 1 || s.divisions > 1000)
      throw InputError(fmt::format("{}: {}divisions = {} out of range [1, 1000]", f.path(), g, s.divisions));
    r.W_one_revolution_percent = f.read_scalar<double>(g + "W_I1_percent");
    r.particles_per_cell_mean = f.read_scalar<double>(g + "Np_ave");
    r.empty_cell_intervals = f.read_scalar<std::int32_t>(g + "empty_cell_intervals");
    const std::size_t nc = r.cells();
    auto read = [&](const char* name, std::vector<double>& v, std::size_t rows, std::size_t cols) {
      v.resize(rows * cols);
      f.read(g + name, v.data(), rows, cols);
    };
    read("cell_tau_D_Pa", r.cell_tau_D_Pa, nc, 1);
    read("cell_sqrt_J2_Pa", r.cell_sqrt_J2_Pa, nc, 1);
    read("cell_strain_per_rev", r.cell_strain_per_rev, nc, 1);
    read("cell_particles_mean", r.cell_particles_mean, nc, 1);
    const std::size_t ni = f.rows(g + "theta_imp_deg");
    r.intervals = static_cast<int>(ni);
    read("theta_imp_deg", r.theta_imp_deg, ni, 1);
    // (none in files before run key v2, nor from a writer that computed none)
    if (f.has(g + "W_I1_by_origin_percent") && f.rows(g + "W_I1_by_origin_percent") > 0)
      read("W_I1_by_origin_percent", r.W_by_origin_percent, ni, 1);
    for (auto [name, v] : interval_tables(r)) read(name, *v, ni, nc);
    r.empty.resize(ni * nc);
    f.read(g + "empty", r.empty.data(), ni, nc);
    out.push_back(std::move(r));
  }
  return out;
}

// /measurement/estimators/NN: each estimator row (host/measurement_estimators.hpp),
// its values per system in the order of /measurement/NN.
inline void write_estimators(h5::File& f, const std::vector<EstimatorRow>& rows) {
  if (!f.has("measurement")) f.group("measurement");
  f.group("measurement/estimators");
  f.write_scalar<std::int32_t>("measurement/estimators/count", static_cast<std::int32_t>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const EstimatorRow& r = rows[k];
    const std::string g = fmt::format("measurement/estimators/{:02d}", k);
    f.group(g);
    f.write_string(g + "/name", r.name);
    for (const auto& o : estimator_options()) f.write_string(g + "/" + o.key, o.value(r.choice));
    f.write_scalar<double>(g + "/interval_deg", r.interval_deg);
    f.write(g + "/W_I1_percent", r.W_percent);
    f.write(g + "/cell_tau_D_max_Pa", r.cell_tau_D_max_Pa);
    f.write(g + "/cell_strain_per_rev_max", r.cell_strain_per_rev_max);
    f.write(g + "/cell_strain_per_rev_mean", r.cell_strain_per_rev_mean);
  }
}

inline std::vector<EstimatorRow> read_estimators(const h5::File& f) {
  std::vector<EstimatorRow> rows;
  if (!f.has("measurement/estimators/count")) return rows;
  const int count = f.read_scalar<std::int32_t>("measurement/estimators/count");
  for (int k = 0; k < count; ++k) {
    const std::string g = fmt::format("measurement/estimators/{:02d}/", k);
    EstimatorRow r;
    r.name = f.read_string(g + "name");
    for (const auto& o : estimator_options()) o.apply(r.choice, f.read_string(g + o.key), f.path() + ": " + g + o.key);
    r.interval_deg = f.read_scalar<double>(g + "interval_deg");
    for (auto [name, v] : {std::pair{"W_I1_percent", &r.W_percent},
                           {"cell_tau_D_max_Pa", &r.cell_tau_D_max_Pa},
                           {"cell_strain_per_rev_max", &r.cell_strain_per_rev_max},
                           {"cell_strain_per_rev_mean", &r.cell_strain_per_rev_mean}}) {
      v->resize(f.rows(g + name));
      f.read(g + name, v->data(), v->size());
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace mixstress
