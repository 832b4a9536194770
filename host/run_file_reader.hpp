#pragma once
// A finished run read back from its HDF5 file (the layout run_file.hpp
// writes): the configuration and the geometry, provenance, snapshots on
// demand, the time series and the measurement systems, for the pictures
// (render/run_data) and the sweep (sweep.hpp).
#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <vector>

#include "bed_config.hpp"
#include "bed_geometry.hpp"
#include "errors.hpp"
#include "hdf5_file.hpp"
#include "measurement_file.hpp"
#include "snapshot_file.hpp"

namespace mixstress {

// The run file's /timeseries as the pictures take it.
struct RunSeries {
  std::vector<double> time_s, revolution, torque_z_Nm, power_W, phase;
};

class RunFileReader {
 public:
  // InputError if the file is missing or no HDF5 file.
  explicit RunFileReader(const std::string& path) : file_(h5::File::open(path)) {
    snapshots_ = mixstress::snapshot_count(file_, kSnapshots);
  }
  const std::string& path() const { return file_.path(); }
  const h5::File& file() const { return file_; }
  bool is_run_file() const { return file_.has("config"); }

  // The inputs of the run; InputError if the file is not a run file.
  BedConfig config() const {
    if (!is_run_file()) throw InputError(path() + ": not a run file (no /config group)");
    BedConfig c;
    for (const auto& p : bed_params()) {
      const std::string name = "config/" + p.section + "." + p.key;
      if (file_.has(name)) p.ref(c) = file_.read_scalar<double>(name) * p.scale;
    }
    if (file_.has("config/impeller.blade")) c.blade = file_.read_string("config/impeller.blade");
    if (c.blade != "retreat" && c.blade != "flat")
      throw InputError(path() + ": config/impeller.blade = '" + c.blade + "' (expected retreat or flat)");
    // (Files of before the choice of law hold no model: the linear one.)
    if (file_.has("config/contact.model")) c.contacts.model = file_.read_string("config/contact.model");
    if (file_.has("config/contact.tangential")) c.contacts.tangential = file_.read_string("config/contact.tangential");
    if (file_.has("config/run.precision")) c.precision = file_.read_string("config/run.precision");
    if (file_.has("config/run.vessel")) c.vessel = file_.read_string("config/run.vessel");
    for (const auto& o : estimator_options())
      if (const std::string name = std::string("config/measurement.") + o.key; file_.has(name))
        o.apply(c.measurement.estimator, file_.read_string(name), path() + ": " + name);
    return c;
  }

  // The key of the inputs it was run with ("" if the file has none).
  std::string run_key() const { return file_.has("provenance/run_key") ? file_.read_string("provenance/run_key") : std::string(); }
  double wall_time_s() const { return file_.read_scalar<double>("provenance/wall_time_s"); }
  std::int64_t particle_count() const { return file_.read_scalar<std::int64_t>("results/particle_count"); }

  std::size_t snapshot_count() const { return snapshots_; }
  // InputError naming k and the valid range.
  Snapshot snapshot(std::size_t k) const {
    check_snapshot(k);
    return read_snapshot(file_, kSnapshots, k);
  }
  SnapshotTime snapshot_time(std::size_t k) const {
    check_snapshot(k);
    return read_snapshot_time(file_, kSnapshots, k);
  }

  RunSeries series() const {
    RunSeries s;
    s.time_s = column("timeseries/time_s");
    s.revolution = column("timeseries/revolution");
    s.torque_z_Nm = column("timeseries/impeller_torque_z_Nm");
    if (file_.has("timeseries/impeller_power_W")) s.power_W = column("timeseries/impeller_power_W");
    if (file_.has("timeseries/phase")) s.phase = column("timeseries/phase");
    if (s.torque_z_Nm.size() != s.time_s.size())
      throw InputError(fmt::format("{}: timeseries has {} times but {} torques", path(), s.time_s.size(), s.torque_z_Nm.size()));
    return s;
  }

  // The measurement systems (empty if the file has none).
  std::vector<SystemResult> measurement() const { return read_measurement(file_); }
  // Every estimator's W, largest tau_D and strain (empty in files before them).
  std::vector<EstimatorRow> estimators() const { return read_estimators(file_); }

 private:
  static constexpr const char* kSnapshots = "snapshots";
  h5::File file_;
  std::size_t snapshots_ = 0;

  void check_snapshot(std::size_t k) const {
    if (k >= snapshots_)
      throw InputError(snapshots_ == 0 ? fmt::format("snapshot {} requested but {} has no snapshots", k, path())
                                       : fmt::format("snapshot {} out of range [0, {}] of {}", k, snapshots_ - 1, path()));
  }
  std::vector<double> column(const std::string& name) const {
    std::vector<double> v(file_.rows(name));
    file_.read(name, v.data(), v.size());
    return v;
  }
};

}  // namespace mixstress
