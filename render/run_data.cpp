#include "run_data.hpp"

#include <fmt/format.h>

#include "host/bed_run.hpp"
#include "host/measurement_file.hpp"

namespace mixstress::render {

ParticleFrame frame_of(const mixstress::Snapshot& s) {
  ParticleFrame f;
  f.time_s = s.time_s;
  f.revolution = s.revolution;
  f.impeller_angle_rad = s.impeller_angle_rad;
  const std::size_t n = s.radius.size();
  f.radius_m = s.radius;
  f.position_m.resize(3 * n);
  f.velocity_m_s.resize(3 * n);
  f.stress_Nm.resize(9 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3<double> p = s.position[i], v = s.velocity[i];
    f.position_m[3 * i] = p.x; f.position_m[3 * i + 1] = p.y; f.position_m[3 * i + 2] = p.z;
    f.velocity_m_s[3 * i] = v.x; f.velocity_m_s[3 * i + 1] = v.y; f.velocity_m_s[3 * i + 2] = v.z;
    for (int k = 0; k < 9; ++k) f.stress_Nm[9 * i + k] = s.contact_stress[i].m[k];
  }
  return f;
}

RunData::RunData(const std::string& path) : file_(h5::File::open(path)) {
  if (!file_.has("config")) throw InputError(path + ": not a run file (no /config group)");
  for (const auto& p : bed_params()) {
    const std::string name = "config/" + p.section + "." + p.key;
    if (file_.has(name)) p.ref(config_) = file_.read_scalar<double>(name) * p.scale;
  }
  if (file_.has("config/impeller.blade")) config_.blade = file_.read_string("config/impeller.blade");
  if (config_.blade != "retreat" && config_.blade != "flat")
    throw InputError(path + ": config/impeller.blade = '" + config_.blade + "' (expected retreat or flat)");
  geometry_ = bed_geometry(config_);
  while (file_.has("snapshots") && file_.has(fmt::format("snapshots/{:05d}", snapshots_))) ++snapshots_;
}

static std::string snap(std::size_t k) { return fmt::format("snapshots/{:05d}", k); }

ParticleFrame RunData::snapshot(std::size_t k) const {
  if (k >= snapshots_)
    throw InputError(snapshots_ == 0 ? fmt::format("snapshot {} requested but {} has no snapshots", k, path())
                                     : fmt::format("snapshot {} out of range [0, {}] of {}", k, snapshots_ - 1, path()));
  const std::string g = snap(k);
  ParticleFrame f;
  f.time_s = file_.read_scalar<double>(g + "/time_s");
  f.revolution = file_.read_scalar<double>(g + "/revolution");
  f.impeller_angle_rad = file_.read_scalar<double>(g + "/impeller_angle_rad");
  const std::size_t n = file_.rows(g + "/radius_m");
  f.position_m.resize(3 * n); f.velocity_m_s.resize(3 * n); f.radius_m.resize(n); f.stress_Nm.resize(9 * n);
  file_.read(g + "/position_m", f.position_m.data(), n, 3);
  file_.read(g + "/velocity_m_s", f.velocity_m_s.data(), n, 3);
  file_.read(g + "/radius_m", f.radius_m.data(), n);
  file_.read(g + "/contact_stress_Nm", f.stress_Nm.data(), n, 9);
  return f;
}

double RunData::snapshot_angle_rad(std::size_t k) const {
  if (k >= snapshots_) return snapshot(k).impeller_angle_rad;  // throws the range error
  return file_.read_scalar<double>(snap(k) + "/impeller_angle_rad");
}
double RunData::snapshot_time_s(std::size_t k) const {
  if (k >= snapshots_) return snapshot(k).time_s;
  return file_.read_scalar<double>(snap(k) + "/time_s");
}

double RunData::snapshot_revolution(std::size_t k) const {
  if (k >= snapshots_) return snapshot(k).revolution;
  return file_.read_scalar<double>(snap(k) + "/revolution");
}

static std::vector<double> read_vec(const h5::File& f, const std::string& name) {
  std::vector<double> v(f.rows(name));
  f.read(name, v.data(), v.size());
  return v;
}

RunSeries RunData::series() const {
  RunSeries s;
  s.time_s = read_vec(file_, "timeseries/time_s");
  s.revolution = read_vec(file_, "timeseries/revolution");
  s.torque_z_Nm = read_vec(file_, "timeseries/impeller_torque_z_Nm");
  if (file_.has("timeseries/impeller_power_W")) s.power_W = read_vec(file_, "timeseries/impeller_power_W");
  if (file_.has("timeseries/phase")) s.phase = read_vec(file_, "timeseries/phase");
  if (s.torque_z_Nm.size() != s.time_s.size())
    throw InputError(fmt::format("{}: timeseries has {} times but {} torques", path(), s.time_s.size(), s.torque_z_Nm.size()));
  return s;
}

std::vector<SystemResult> RunData::measurement() const { return read_measurement(file_); }

}  // namespace mixstress::render
