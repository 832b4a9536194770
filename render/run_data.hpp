#pragma once
// A finished run read back from its HDF5 file (host/run_file.hpp layout, plus
// /measurement): configuration and geometry, snapshots on demand, the time
// series and the measurement systems.
#include <cstdint>
#include <string>
#include <vector>

#include "host/bed_config.hpp"
#include "host/hdf5_file.hpp"
#include "host/measurement.hpp"

namespace mixstress {
struct Snapshot;
}
namespace mixstress::render {

struct ParticleFrame {
  double time_s = 0, revolution = 0, impeller_angle_rad = 0;
  std::vector<double> position_m, velocity_m_s, radius_m, stress_Nm;  // 3n, 3n, n, 9n
  std::size_t size() const { return radius_m.size(); }
};

// A snapshot of a run in memory, as the pictures take it.
ParticleFrame frame_of(const mixstress::Snapshot& s);  // host/bed_run.hpp

struct RunSeries {
  std::vector<double> time_s, revolution, torque_z_Nm, power_W, phase;
};

class RunData {
 public:
  explicit RunData(const std::string& path);  // InputError if missing or not a run file
  const std::string& path() const { return file_.path(); }
  const BedConfig& config() const { return config_; }
  const MixerGeometry& geometry() const { return geometry_; }
  std::size_t snapshot_count() const { return snapshots_; }
  // InputError naming k and the valid range.
  ParticleFrame snapshot(std::size_t k) const;
  double snapshot_angle_rad(std::size_t k) const;
  double snapshot_time_s(std::size_t k) const;
  double snapshot_revolution(std::size_t k) const;
  RunSeries series() const;
  std::vector<SystemResult> measurement() const;  // empty if the file has none (host/measurement_file.hpp)

 private:
  h5::File file_;
  BedConfig config_;
  MixerGeometry geometry_;
  std::size_t snapshots_ = 0;
};

}  // namespace mixstress::render
