#pragma once
// The run's HDF5 file: configuration and provenance, time series, particle
// snapshots, and an XDMF sidecar so ParaView opens the snapshots as a time
// series (read back by run_file_reader.hpp). Both files are written under a temporary name and renamed at the
// end, so an interrupted run never leaves a truncated file.
#include <omp.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "bed_run.hpp"
#include "git_revision.hpp"
#include "hdf5_file.hpp"
#include "machine.hpp"
#include "measurement_file.hpp"

#ifndef MIXSTRESS_BUILD_TYPE
#define MIXSTRESS_BUILD_TYPE "unknown"
#endif

namespace mixstress {

inline constexpr const char* kVersion = "0.1.0";

namespace run_file_detail {

inline void write_config_group(h5::File& f, const BedConfig& cfg) {
  f.group("config");
  BedConfig c = cfg;
  for (const auto& p : bed_params()) f.write_scalar<double>("config/" + p.section + "." + p.key, p.ref(c) / p.scale);
  f.write_string("config/impeller.blade", cfg.blade);
  f.write_string("config/contact.model", cfg.contacts.model);
  f.write_string("config/contact.tangential", cfg.contacts.tangential);
  f.write_string("config/run.precision", cfg.precision);
  f.write_string("config/run.vessel", cfg.vessel);
  for (const auto& o : estimator_options()) f.write_string(std::string("config/measurement.") + o.key, o.value(cfg.measurement.estimator));
  f.write("config/measurement.sectors_deg", cfg.measurement.sectors_deg);
  f.write("config/measurement.divisions", cfg.measurement.divisions);
}

inline void write_provenance_group(h5::File& f, const BedConfig& cfg, const BedResult& r) {
  f.group("provenance");
  f.write_string("provenance/version", kVersion);
  f.write_string("provenance/git_revision", git_revision());
  f.write_string("provenance/build_type", MIXSTRESS_BUILD_TYPE);
  f.write_string("provenance/run_key", run_key(cfg));
  f.write_scalar<std::int32_t>("provenance/threads", omp_get_max_threads());
  f.write_string("provenance/machine", machine_description());
  f.write_scalar<double>("provenance/wall_time_s", r.wall_s);
}

inline void write_results_group(h5::File& f, const BedResult& r) {
  f.group("results");
  f.write_scalar<std::int64_t>("results/particle_count", static_cast<std::int64_t>(r.particles));
  f.write_scalar<double>("results/bed_mass_kg", r.bed_mass_kg);
  f.write_scalar<double>("results/settled_bed_height_m", r.settled.height_m);
  f.write_scalar<double>("results/settled_solid_fraction", r.settled.solid_fraction);
  f.write_scalar<double>("results/dt_s", r.dt_s);
  f.write_scalar<double>("results/dt_over_tc", r.dt_over_tc);
  f.write_scalar<double>("results/steady_state_revolution", r.run.steady_revolution);
  // The phases (simulated and wall time; the wall times across resumes).
  f.write_scalar<std::int32_t>("results/settled_bed_reused", r.run.settled_bed_reused ? 1 : 0);
  f.write_scalar<double>("results/settle_time_s", r.run.settle_time_s);
  f.write_scalar<double>("results/measure_start_time_s", r.run.measure_start_time_s);
  f.write_scalar<double>("results/end_time_s", r.end_time_s);
  f.write("results/phase_wall_s", std::vector<double>(r.run.phase_wall_s.begin(), r.run.phase_wall_s.end()));
  f.write_scalar<double>("results/mean_impeller_torque_z_Nm", r.mean_torque_measured_Nm);
  f.write_scalar<std::int64_t>("results/particles_lost", r.particles_lost);
  // Empty for a run that ended well; else the physics error that stopped it
  // (the results are then of what was computed until then).
  f.write_string("results/stopped_by", r.stopped_by);
  std::string warnings;
  for (const auto& w : r.warnings) warnings += w + "\n";
  f.write_string("results/warnings", warnings);
  f.write_scalar<double>("results/largest_overlap_m", r.largest_overlap_m);
  f.write_scalar<double>("results/largest_overlap_over_smallest_radius", r.largest_overlap_m / r.smallest_radius_m);
  f.write("results/half_revolution_mean_torque_z_Nm", r.run.half_rev_torque);
  f.write_scalar<double>("results/measurement_cost_fraction_of_step", r.measurement_cost_fraction());
  f.write_scalar<double>("results/measurement_reduction_s_per_sample",
                         r.measurement.sample_count() > 0 ? r.measurement.reduction_seconds() / double(r.measurement.sample_count()) : 0.0);
}

inline void write_series_group(h5::File& f, const TimeSeries& run_series) {
  f.group("timeseries");
  TimeSeries series = run_series;
  series.for_each([&](const char* name, std::vector<double>& v) { f.write(std::string("timeseries/") + name, v); });
}

// Closes a sidecar being written at part_path; on a failed write (a full
// disk) removes it and throws IoError.
inline void close_sidecar(std::ofstream& x, const std::string& part_path) {
  x.close();
  if (!x) {
    const std::string why = std::strerror(errno);
    std::remove(part_path.c_str());
    throw IoError("cannot write " + part_path + ": " + why);
  }
}

// The XDMF sidecar at part_path, pointing into the run file h5name; removed
// again if it cannot be written.
inline void write_xdmf(const std::string& part_path, const std::string& h5name, const std::vector<Snapshot>& snapshots) {
  std::ofstream x(part_path);
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n<Grid Name=\"particles\" GridType=\"Collection\" "
       "CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const auto n = snapshots[k].position.size();
    const std::string g = snapshot_group("snapshots", k);
    x << fmt::format("<Grid Name=\"t{}\"><Time Value=\"{}\"/>\n", k, snapshots[k].time_s);
    x << fmt::format("<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\"/>\n", n);
    x << fmt::format(
        "<Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"{} 3\" NumberType=\"Float\" Precision=\"8\" "
        "Format=\"HDF\">{}:/{}/position_m</DataItem></Geometry>\n",
        n, h5name, g);
    for (auto [name, dims] : {std::pair{"velocity_m_s", 3}, {"angular_velocity_rad_s", 3}, {"radius_m", 1}, {"contact_stress_Nm", 9}}) {
      // A snapshot without contact stresses (its contact_stress empty, the
      // dataset 0 x 9) has no such attribute: N x 9 would not be its shape.
      if (dims == 9 && snapshots[k].contact_stress.size() != n) continue;
      x << fmt::format(
          "<Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\"><DataItem Dimensions=\"{}{}\" "
          "NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">{}:/{}/{}</DataItem></Attribute>\n",
          name,
          dims == 3   ? "Vector"
          : dims == 9 ? "Tensor"
                      : "Scalar",
          n, dims == 1 ? "" : fmt::format(" {}", dims), h5name, g, name);
    }
    x << "</Grid>\n";
  }
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
  close_sidecar(x, part_path);
}

// The sidecar goes with the run file: neither is left when either fails.
inline void commit_with_sidecar(h5::File& f, const std::string& xmf) {
  try {
    f.commit();
  } catch (...) {
    std::remove((xmf + ".part").c_str());
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(xmf + ".part", xmf, ec);
  if (ec) {
    std::remove((xmf + ".part").c_str());
    throw IoError("cannot rename " + xmf + ".part to " + xmf + ": " + ec.message());
  }
}

}  // namespace run_file_detail

inline void write_run_file(const std::string& path, const BedConfig& cfg, const BedResult& r) {
  using namespace run_file_detail;
  h5::File f = h5::File::create(path);
  write_config_group(f, cfg);
  write_provenance_group(f, cfg, r);
  write_results_group(f, r);
  write_measurement(f, r.systems, cfg.measurement.law);
  write_estimators(f, r.estimators);
  write_series_group(f, r.run.series);
  write_snapshots(f, "snapshots", r.snapshots);
  // XDMF sidecar next to the file (written first, renamed with it).
  const std::string xmf = std::filesystem::path(path).replace_extension(".xmf").string();
  write_xdmf(xmf + ".part", std::filesystem::path(path).filename().string(), r.snapshots);
  commit_with_sidecar(f, xmf);
}

// A study case's summary beside its run file: the run file without its
// snapshots (a few hundred kB), read back as the case when the run file is
// gone, so a study spread over sessions that keep only the repository goes
// on where it stopped (docs/trade-study.md).
inline std::string run_summary_path(const std::string& run_path) {
  return std::filesystem::path(run_path).replace_extension(".summary.h5").string();
}
inline void write_run_summary(const std::string& run_path) {
  const h5::File run = h5::File::open(run_path);
  h5::File f = h5::File::create(run_summary_path(run_path));
  for (const char* g : {"config", "provenance", "results", "measurement", "timeseries"})
    if (run.has(g)) f.copy_from(run, g);
  f.commit();
}

}  // namespace mixstress
