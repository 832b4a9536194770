#pragma once
// Particle snapshots of a run and their layout in HDF5, written and read in
// this one place: the run file's /snapshots and a checkpoint's
// /run/snapshots hold the same groups NNNNN (time, revolution, impeller
// angle, and the particles' arrays).
#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <vector>

#include "errors.hpp"
#include "hdf5_file.hpp"
#include "kernels/vec3.hpp"

namespace mixstress {

struct Snapshot {
  double time_s, revolution;
  double impeller_angle_rad;  // lab-frame angle of blade 1's tip (body +x axis)
  std::vector<Vec3<double>> position, velocity, angular_velocity;
  std::vector<double> radius;
  std::vector<std::int32_t> id;
  std::vector<Mat3<double>> contact_stress;  // N m, sum_c f (x) l per particle
};

// What a run keeps of its particles (snapshots, the final state) is in
// double whatever their precision (run.precision): the run file's one
// layout. Copies for double, the same values widened for float.
template <class T>
std::vector<double> as_double(const std::vector<T>& v) {
  return std::vector<double>(v.begin(), v.end());
}
template <class T>
std::vector<Vec3<double>> as_double(const std::vector<Vec3<T>>& v) {
  std::vector<Vec3<double>> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = cast<double>(v[i]);
  return out;
}
template <class T>
std::vector<Mat3<double>> as_double(const std::vector<Mat3<T>>& v) {
  std::vector<Mat3<double>> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 9; ++k) out[i].m[k] = double(v[i].m[k]);
  return out;
}

// When a snapshot was taken: what a sequence of pictures plans its frames by.
struct SnapshotTime {
  double time_s = 0, revolution = 0, impeller_angle_rad = 0;
};

inline std::string snapshot_group(const std::string& prefix, std::size_t k) { return fmt::format("{}/{:05d}", prefix, k); }

// Snapshots under `prefix` (the run file's /snapshots, or a checkpoint's).
inline void write_snapshots(h5::File& f, const std::string& prefix, const std::vector<Snapshot>& snaps) {
  f.group(prefix);
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    const Snapshot& s = snaps[k];
    const std::string g = snapshot_group(prefix, k);
    f.group(g);
    f.write_scalar<double>(g + "/time_s", s.time_s);
    f.write_scalar<double>(g + "/revolution", s.revolution);
    f.write_scalar<double>(g + "/impeller_angle_rad", s.impeller_angle_rad);
    // data(), not &v[0]: a snapshot of no particles is valid, and [0] of an empty vector is not.
    f.write(g + "/position_m", reinterpret_cast<const double*>(s.position.data()), s.position.size(), 3);
    f.write(g + "/velocity_m_s", reinterpret_cast<const double*>(s.velocity.data()), s.velocity.size(), 3);
    f.write(g + "/angular_velocity_rad_s", reinterpret_cast<const double*>(s.angular_velocity.data()), s.angular_velocity.size(), 3);
    f.write(g + "/radius_m", s.radius);
    f.write(g + "/id", s.id);
    f.write(g + "/contact_stress_Nm", reinterpret_cast<const double*>(s.contact_stress.data()), s.contact_stress.size(), 9);
  }
}

// How many snapshots lie under `prefix` (0 if none).
inline std::size_t snapshot_count(const h5::File& f, const std::string& prefix) {
  std::size_t n = 0;
  while (f.has(prefix) && f.has(snapshot_group(prefix, n))) ++n;
  return n;
}

inline SnapshotTime read_snapshot_time(const h5::File& f, const std::string& prefix, std::size_t k) {
  const std::string g = snapshot_group(prefix, k);
  return {f.read_scalar<double>(g + "/time_s"), f.read_scalar<double>(g + "/revolution"), f.read_scalar<double>(g + "/impeller_angle_rad")};
}

// Snapshot k under `prefix`; the caller checks k against snapshot_count.
inline Snapshot read_snapshot(const h5::File& f, const std::string& prefix, std::size_t k) {
  const std::string g = snapshot_group(prefix, k);
  const SnapshotTime t = read_snapshot_time(f, prefix, k);
  Snapshot s;
  s.time_s = t.time_s;
  s.revolution = t.revolution;
  s.impeller_angle_rad = t.impeller_angle_rad;
  const std::size_t n = f.rows(g + "/radius_m");
  s.position.resize(n);
  s.velocity.resize(n);
  s.angular_velocity.resize(n);
  s.radius.resize(n);
  s.id.resize(n);
  s.contact_stress.resize(n);
  f.read(g + "/position_m", reinterpret_cast<double*>(s.position.data()), n, 3);
  f.read(g + "/velocity_m_s", reinterpret_cast<double*>(s.velocity.data()), n, 3);
  f.read(g + "/angular_velocity_rad_s", reinterpret_cast<double*>(s.angular_velocity.data()), n, 3);
  f.read(g + "/radius_m", s.radius.data(), n);
  f.read(g + "/id", s.id.data(), n);
  f.read(g + "/contact_stress_Nm", reinterpret_cast<double*>(s.contact_stress.data()), n, 9);
  return s;
}

inline void read_snapshots(const h5::File& f, const std::string& prefix, std::vector<Snapshot>& snaps) {
  snaps.clear();
  const std::size_t n = snapshot_count(f, prefix);
  for (std::size_t k = 0; k < n; ++k) snaps.push_back(read_snapshot(f, prefix, k));
}

}  // namespace mixstress
