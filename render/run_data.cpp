#include "run_data.hpp"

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
    f.position_m[3 * i] = p.x;
    f.position_m[3 * i + 1] = p.y;
    f.position_m[3 * i + 2] = p.z;
    f.velocity_m_s[3 * i] = v.x;
    f.velocity_m_s[3 * i + 1] = v.y;
    f.velocity_m_s[3 * i + 2] = v.z;
    for (int k = 0; k < 9; ++k) f.stress_Nm[9 * i + k] = s.contact_stress[i].m[k];
  }
  return f;
}

RunData::RunData(const std::string& path) : reader_(path), config_(reader_.config()), geometry_(bed_geometry(config_)) {}

}  // namespace mixstress::render
