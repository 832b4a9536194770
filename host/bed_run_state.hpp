#pragma once
// The run's own state in a checkpoint (beside the simulation's), and the
// key of the inputs a checkpoint or run file belongs to.
#include <fmt/format.h>

#include <string>
#include <utility>

#include "bed_config.hpp"
#include "bed_run_types.hpp"
#include "hdf5_file.hpp"

namespace mixstress {

// The precision in a key: nothing for double (the keys of before the
// choice). In the run's and the steady state's (the state's own precision:
// a float reference's state is not a double study's), not in the settled
// bed's (a float run stirs the bed settled in double, converted; a study's
// float variant starts from the double reference's steady state, converted,
// by the reference's key).
inline std::string precision_key(const BedConfig& c) { return c.precision == "double" ? "" : " run.precision=" + c.precision; }

inline std::string run_key(const BedConfig& c) {
  // v2: the measurement intervals counted from theta_imp = 0 (a v1 run's sums are binned otherwise).
  std::string key = "agitated-bed run v3" + model_key(c) + precision_key(c) + vessel_key(c);
  BedConfig copy = c;
  for (const auto& p : bed_params())
    if (applies(p, c) && p.key != "threads" && p.key != "checkpoint_minutes" && p.section != "guard")
      key += fmt::format(" {}.{}={}", p.section, p.key, p.ref(copy));
  for (double v : c.measurement.sectors_deg) key += fmt::format(" sector={}", v);
  for (double v : c.measurement.divisions) key += fmt::format(" divisions={}", v);
  return key + " blade=" + c.blade;
}

// Whether an input shapes the run's state when the measurement begins (the
// bed, the impeller, the contacts, the time step, settling and spin-up), or
// only what is measured and recorded from there (measurement, attrition,
// output, guards, the measured revolutions, threads).
inline bool shapes_the_steady_state(const BedParam& p) {
  for (const char* s : {"measurement", "attrition", "output", "guard", "run"})
    if (p.section == s) return false;
  // The near list's shell changes which pairs are tested each step, never
  // a force (kernels/near_list.hpp; test_bed_study holds it to the bit).
  if (p.section == "lists" && p.key == "near_shell_fraction") return false;
  return !(p.section == "time" && p.key == "revolutions");
}

// The key of a study's common steady state (BedRunControl::steady_state_path):
// the inputs that shape it, so every variant that only measures otherwise
// may start from it.
inline std::string steady_state_key(const BedConfig& c) {
  std::string key = "agitated-bed steady state v1" + model_key(c) + precision_key(c) + vessel_key(c);
  BedConfig copy = c;
  for (const auto& p : bed_params())
    if (applies(p, c) && shapes_the_steady_state(p)) key += fmt::format(" {}.{}={}", p.section, p.key, p.ref(copy));
  return key + " blade=" + c.blade;
}

namespace detail {
inline void write_run_state(h5::File& f, const BedRunState& s) {
  f.group("run");
  f.write_scalar<std::int32_t>("run/phase", static_cast<std::int32_t>(s.phase));
  for (auto [name, v] : {std::pair{"start_time_s", s.start_time_s},
                         {"start_angle_rad", s.start_angle_rad},
                         {"steady_revolution", s.steady_revolution},
                         {"measure_start_rev", s.measure_start_rev},
                         {"torque_sum", s.torque_sum},
                         {"torque_steps", s.torque_steps},
                         {"next_sample_s", s.next_sample_s},
                         {"next_snapshot_rev", s.next_snapshot_rev},
                         {"settled_height_m", s.settled_height_m},
                         {"settled_solid_fraction", s.settled_solid_fraction}})
    f.write_scalar<double>(std::string("run/") + name, v);
  f.write("run/half_rev_torque", s.half_rev_torque);
  f.write("run/phase_wall_s", std::vector<double>(s.phase_wall_s.begin(), s.phase_wall_s.end()));
  f.write_scalar<double>("run/settle_time_s", s.settle_time_s);
  f.write_scalar<double>("run/measure_start_time_s", s.measure_start_time_s);
  f.write_scalar<std::int32_t>("run/settled_bed_reused", s.settled_bed_reused ? 1 : 0);
  f.group("run/series");
  TimeSeries series = s.series;
  series.for_each([&](const char* name, std::vector<double>& v) { f.write(std::string("run/series/") + name, v); });
}
inline void read_run_state(const h5::File& f, BedRunState& s) {
  s.phase = static_cast<BedPhase>(f.read_scalar<std::int32_t>("run/phase"));
  for (auto [name, v] : {std::pair{"start_time_s", &s.start_time_s},
                         {"start_angle_rad", &s.start_angle_rad},
                         {"steady_revolution", &s.steady_revolution},
                         {"measure_start_rev", &s.measure_start_rev},
                         {"torque_sum", &s.torque_sum},
                         {"torque_steps", &s.torque_steps},
                         {"next_sample_s", &s.next_sample_s},
                         {"next_snapshot_rev", &s.next_snapshot_rev},
                         {"settled_height_m", &s.settled_height_m},
                         {"settled_solid_fraction", &s.settled_solid_fraction}})
    *v = f.read_scalar<double>(std::string("run/") + name);
  s.half_rev_torque.resize(f.rows("run/half_rev_torque"));
  f.read("run/half_rev_torque", s.half_rev_torque.data(), s.half_rev_torque.size());
  if (f.has("run/phase_wall_s") && f.rows("run/phase_wall_s") == s.phase_wall_s.size()) {  // (not in older checkpoints)
    f.read("run/phase_wall_s", s.phase_wall_s.data(), s.phase_wall_s.size());
    s.settle_time_s = f.read_scalar<double>("run/settle_time_s");
    s.measure_start_time_s = f.read_scalar<double>("run/measure_start_time_s");
    s.settled_bed_reused = f.read_scalar<std::int32_t>("run/settled_bed_reused") != 0;
  }
  s.series.for_each([&](const char* name, std::vector<double>& v) {
    const std::string path = std::string("run/series/") + name;
    v.resize(f.rows(path));
    f.read(path, v.data(), v.size());
  });
}
}  // namespace detail

}  // namespace mixstress
