#pragma once
// A finished run as the pictures take it: the host's reader of the run file
// (host/run_file_reader.hpp) with its configuration and geometry read once
// and its snapshots as flat frames.
#include <string>
#include <vector>

#include "host/bed_config.hpp"
#include "host/run_file_reader.hpp"

namespace mixstress::render {

struct ParticleFrame {
  double time_s = 0, revolution = 0, impeller_angle_rad = 0;
  std::vector<double> position_m, velocity_m_s, radius_m, stress_Nm;  // 3n, 3n, n, 9n
  std::size_t size() const { return radius_m.size(); }
};

// A snapshot of a run, in memory or read back, as the pictures take it.
ParticleFrame frame_of(const mixstress::Snapshot& s);

class RunData {
 public:
  explicit RunData(const std::string& path);  // InputError if missing or not a run file
  const std::string& path() const { return reader_.path(); }
  const h5::File& file() const { return reader_.file(); }  // for what the report reads beyond the pictures' needs
  const BedConfig& config() const { return config_; }
  const MixerGeometry& geometry() const { return geometry_; }
  std::size_t snapshot_count() const { return reader_.snapshot_count(); }
  // InputError naming k and the valid range.
  ParticleFrame snapshot(std::size_t k) const { return frame_of(reader_.snapshot(k)); }
  double snapshot_angle_rad(std::size_t k) const { return reader_.snapshot_time(k).impeller_angle_rad; }
  double snapshot_time_s(std::size_t k) const { return reader_.snapshot_time(k).time_s; }
  double snapshot_revolution(std::size_t k) const { return reader_.snapshot_time(k).revolution; }
  RunSeries series() const { return reader_.series(); }
  std::vector<SystemResult> measurement() const { return reader_.measurement(); }  // empty if the file has none

 private:
  RunFileReader reader_;
  BedConfig config_;
  MixerGeometry geometry_;
};

}  // namespace mixstress::render
