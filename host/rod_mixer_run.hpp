#pragma once
// The phases of a rod mixer run after settling (scenarios/rod_mixer.cpp):
// spin-up, half a revolution at a time, until two successive half
// revolutions' mean torques agree within the tolerance (at least two, at
// most the cap), then the measured revolutions, the rods' stresses sampled
// every sample interval. Resumable: the run's state (RodMixerRunState) is
// saved with the simulation's in a checkpoint at a half revolution's or a
// sample's end (every checkpoint_minutes, on a signal, or at a test's
// stop), and a run resumed from it goes on to the same bits.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "hdf5_file.hpp"
#include "rod_mixer.hpp"
#include "rod_point_loads.hpp"
#include "rod_stress_sampler.hpp"
#include "state_file.hpp"

namespace mixstress {

struct RodMixerRunState {
  std::int32_t phase = 0;  // 0 spin-up, 1 measuring, 2 done
  std::int32_t half_revolutions = 0;
  double last_half_torque_Nm = 0;
  std::int64_t half_steps = 0;  // into the current spin-up half revolution, and its torque sum
  double half_torque_sum_Nm = 0;
  std::int32_t steady = 0;  // the spin-up ended on the tolerance (else the cap)
  std::int64_t measured_steps = 0;
  double torque_sum_Nm = 0;                             // over the measured steps
  std::vector<double> sample_time_s, sample_torque_Nm;  // per sample: the mean since the last
  RodStressSampler sampler;
  std::vector<VesselPlace> places;  // per rod-sample, with sampler.peaks
  // Wall time [s] after settling (all parts of a resumed run) and, of it, in
  // the sampled steps of the measured phase (their force pass with the
  // recording, and the sampler): what the sampling costs.
  double wall_s = 0, measured_wall_s = 0, sampled_steps_wall_s = 0;
  double settled_top_m = 0;  // the settled bed's highest rod centre
};

struct RodRunControl {
  std::string checkpoint_path;  // "": none
  double checkpoint_minutes = 30;
  std::int64_t stop_after_samples = -1;       // >= 0: checkpoint and stop there (the restart's tests)
  std::int64_t stop_after_spinup_steps = -1;  // >= 0: the same, at the first poll of the spin-up past this step
  const std::atomic<int>* stop = nullptr;     // set by a signal: checkpoint and stop
};

// Every input that shapes the run after settling, for its checkpoint's key.
inline std::string rod_mixer_run_key(const RodMixerConfig& c) {
  return fmt::format("rod_mixer run v1 {} rpm={} spinup={} tol={} measured={} sample={} sections={} angles={}", rod_mixer_bed_inputs(c),
                     c.geometry.rpm, c.max_spinup_revolutions, c.torque_tolerance, c.measured_revolutions, c.sample_interval_s,
                     c.stress.sections, c.stress.angles);
}

// The rod-samples as rows (the run file's and the checkpoint's table).
inline constexpr std::size_t kPeakColumns = 15;
inline constexpr const char* kPeakColumnNames =
    "rod_id,time_s,stress_Pa,s_over_L,phi_rad,section,centre_stress_Pa,x_m,y_m,z_m,axis_x,axis_y,axis_z,r_m,ahead_of_blade_rad";
inline std::vector<double> peak_rows(const std::vector<RodStressPeak>& peaks, const std::vector<VesselPlace>& places) {
  std::vector<double> rows;
  rows.reserve(peaks.size() * kPeakColumns);
  for (std::size_t k = 0; k < peaks.size(); ++k) {
    const RodStressPeak& p = peaks[k];
    const double r[kPeakColumns] = {double(p.rod_id),  p.time_s,           p.stress_Pa,    p.s_over_length, p.phi_rad,
                                    double(p.section), p.centre_stress_Pa, p.position_m.x, p.position_m.y,  p.position_m.z,
                                    p.axis.x,          p.axis.y,           p.axis.z,       places[k].r_m,   places[k].ahead_rad};
    rows.insert(rows.end(), r, r + kPeakColumns);
  }
  return rows;
}
inline void read_peak_rows(const std::vector<double>& rows, std::vector<RodStressPeak>& peaks, std::vector<VesselPlace>& places) {
  peaks.clear();
  places.clear();
  for (std::size_t k = 0; k + kPeakColumns <= rows.size(); k += kPeakColumns) {
    const double* r = rows.data() + k;
    peaks.push_back({std::int32_t(r[0]), r[1], r[2], r[3], r[4], int(r[5]), r[6], {r[7], r[8], r[9]}, {r[10], r[11], r[12]}});
    places.push_back({r[13], r[9], r[14]});
  }
}

namespace detail {
inline void write_rod_run_state(h5::File& f, const RodMixerRunState& s) {
  f.group("run");
  f.write_scalar("run/phase", s.phase);
  f.write_scalar("run/half_revolutions", s.half_revolutions);
  f.write_scalar("run/last_half_torque_Nm", s.last_half_torque_Nm);
  f.write_scalar("run/half_steps", s.half_steps);
  f.write_scalar("run/half_torque_sum_Nm", s.half_torque_sum_Nm);
  f.write_scalar("run/steady", s.steady);
  f.write_scalar("run/measured_steps", s.measured_steps);
  f.write_scalar("run/torque_sum_Nm", s.torque_sum_Nm);
  f.write_scalar("run/wall_s", s.wall_s);
  f.write_scalar("run/measured_wall_s", s.measured_wall_s);
  f.write_scalar("run/sampled_steps_wall_s", s.sampled_steps_wall_s);
  f.write_scalar("run/settled_top_m", s.settled_top_m);
  f.write("run/sample_time_s", s.sample_time_s);
  f.write("run/sample_torque_Nm", s.sample_torque_Nm);
  const RodStressSampler& m = s.sampler;
  for (const auto& [name, v] : {std::pair{"axial", &m.axial_sum_N},
                                {"shear", &m.shear_sum_N},
                                {"twist", &m.twist_sum_Nm},
                                {"bending", &m.bending_sum_Nm},
                                {"s_over_length", &m.s_over_length_sum},
                                {"stress", &m.stress_sum_Pa}})
    f.write(std::string("run/sum_") + name, *v);
  f.write_scalar("run/rod_samples", m.rod_samples);
  f.write_scalar("run/samples", m.samples);
  const std::vector<double> rows = peak_rows(m.peaks, s.places);
  f.write("run/peaks", rows.data(), m.peaks.size(), kPeakColumns);
}
inline void read_rod_run_state(const h5::File& f, RodMixerRunState& s) {
  s.phase = f.read_scalar<std::int32_t>("run/phase");
  s.half_revolutions = f.read_scalar<std::int32_t>("run/half_revolutions");
  s.last_half_torque_Nm = f.read_scalar<double>("run/last_half_torque_Nm");
  s.steady = f.read_scalar<std::int32_t>("run/steady");
  s.measured_steps = f.read_scalar<std::int64_t>("run/measured_steps");
  s.torque_sum_Nm = f.read_scalar<double>("run/torque_sum_Nm");
  if (f.has("run/wall_s")) {  // not in the checkpoints of the first version
    s.half_steps = f.read_scalar<std::int64_t>("run/half_steps");
    s.half_torque_sum_Nm = f.read_scalar<double>("run/half_torque_sum_Nm");
    s.wall_s = f.read_scalar<double>("run/wall_s");
    s.measured_wall_s = f.read_scalar<double>("run/measured_wall_s");
    s.sampled_steps_wall_s = f.read_scalar<double>("run/sampled_steps_wall_s");
    s.settled_top_m = f.read_scalar<double>("run/settled_top_m");
  }
  const auto vec = [&](const std::string& name, std::vector<double>& v) {
    v.resize(f.rows(name));
    f.read(name, v.data(), v.size());
  };
  vec("run/sample_time_s", s.sample_time_s);
  vec("run/sample_torque_Nm", s.sample_torque_Nm);
  RodStressSampler& m = s.sampler;
  for (const auto& [name, v] : {std::pair{"axial", &m.axial_sum_N},
                                {"shear", &m.shear_sum_N},
                                {"twist", &m.twist_sum_Nm},
                                {"bending", &m.bending_sum_Nm},
                                {"s_over_length", &m.s_over_length_sum},
                                {"stress", &m.stress_sum_Pa}}) {
    const std::size_t expected = v->size();
    vec(std::string("run/sum_") + name, *v);
    if (v->size() != expected)
      throw InputError(fmt::format("checkpoint: run/sum_{} has {} values, this run's sections x angles {}", name, v->size(), expected));
  }
  m.rod_samples = f.read_scalar<std::int64_t>("run/rod_samples");
  m.samples = f.read_scalar<std::int64_t>("run/samples");
  const std::size_t n = f.rows("run/peaks");
  std::vector<double> rows(n * kPeakColumns);
  f.read("run/peaks", rows.data(), n, kPeakColumns);
  read_peak_rows(rows, m.peaks, s.places);
}

// A progress line. The spin-up's ETA is to its revolution cap (it ends
// earlier once the torque is steady): an upper bound.
inline void rod_progress(const char* phase, double time_s, double revs, double revs_end, double rate_steps_s, double eta_s) {
  const char* bound = std::strcmp(phase, "spin-up") == 0 ? "<= " : "";
  std::fprintf(stderr,
               isatty(STDERR_FILENO) ? "\r%s: t = %.4f s, %.2f of %.2f rev, %.0f steps/s, ETA %s%.0f s   "
                                     : "%s: t = %.4f s, %.2f of %.2f rev, %.0f steps/s, ETA %s%.0f s\n",
               phase, time_s, revs, revs_end, rate_steps_s, bound, eta_s);
}

// Steps per second since the last call: what the run does now, not since it
// began (the machine's load changes over a long run, and an average from
// the start makes the ETA hours wrong).
class RecentRate {
 public:
  using clock = std::chrono::steady_clock;
  double operator()(std::int64_t steps_run) {
    const auto now = clock::now();
    const double s = std::chrono::duration<double>(now - at_).count();
    const double r = s > 0 ? double(steps_run - steps_) / s : 0.0;
    at_ = now, steps_ = steps_run;
    return r;
  }

 private:
  clock::time_point at_ = clock::now();
  std::int64_t steps_ = 0;
};

// The sample of the step just made: the rods' stresses from its recorded
// loads, where each rod is relative to the blades, the mean torque since
// the last sample.
template <class Sim>
void take_rod_sample(Sim& sim, int body, const RodMixerConfig& c, const RodPointLoads<double>& rec, double mean_torque_Nm,
                     RodMixerRunState& st) {
  const std::size_t first = st.sampler.peaks.size();
  st.sampler.sample(sim.particles, rec, sim.settings().gravity_m_s2, sim.time_s);
  const double angle = sim.bodies()[std::size_t(body)].angle_rad;
  for (std::size_t p = first; p < st.sampler.peaks.size(); ++p)
    st.places.push_back(vessel_place(st.sampler.peaks[p].position_m, angle, c.geometry.blade_count));
  st.sample_time_s.push_back(sim.time_s);
  st.sample_torque_Nm.push_back(mean_torque_Nm);
}
}  // namespace detail

// Runs the phases from where `st` is to the end, or to a stop (returns
// false: the checkpoint holds the run). The impeller must turn already.
template <class Sim>
bool advance_rod_mixer(Sim& sim, int body, const RodMixerConfig& c, RodMixerRunState& st, const RodRunControl& ctl) {
  using clock = std::chrono::steady_clock;
  const double omega = c.geometry.omega_rad_s();
  const auto wall0 = clock::now();
  auto last_checkpoint = wall0, last_wall = wall0;
  const auto since_s = [](clock::time_point& t) {  // seconds since t, and t moved to now
    const auto t0 = std::exchange(t, clock::now());
    return std::chrono::duration<double>(t - t0).count();
  };
  std::int64_t steps_run = 0;
  detail::RecentRate recent;
  const auto progress = [&](const char* phase, double revs, double revs_end, double steps_left) {  // (steps to the end or cap)
    const double rate = recent(steps_run);
    detail::rod_progress(phase, sim.time_s, revs, revs_end, rate, rate > 0 ? steps_left / rate : 0.0);
  };
  // At a boundary: a checkpoint if one is due; true if the run stops here.
  const auto boundary = [&](bool test_stop) {
    const bool stop = test_stop || (ctl.stop && ctl.stop->load() != 0);
    const bool due = std::chrono::duration<double>(clock::now() - last_checkpoint).count() > 60 * ctl.checkpoint_minutes;
    st.wall_s += since_s(last_wall);
    if ((stop || due) && !ctl.checkpoint_path.empty()) {
      save_state(sim, ctl.checkpoint_path, rod_mixer_run_key(c), [&](h5::File& f) { detail::write_rod_run_state(f, st); });
      last_checkpoint = clock::now();
    }
    return stop;
  };
  const std::int64_t half = std::llround(M_PI / omega / sim.dt());
  // A stop or a due checkpoint is looked at every kPoll steps (a half
  // revolution can take many minutes); the checkpoint then holds the part
  // of the half revolution done.
  constexpr std::int64_t kPoll = 2000;
  while (st.phase == 0) {
    while (st.half_steps < half) {
      sim.step();
      st.half_torque_sum_Nm += sim.body_load(body).torque.z;
      ++st.half_steps, ++steps_run;
      if (st.half_steps % kPoll != 0 || st.half_steps == half) continue;
      if (st.half_steps % (25 * kPoll) == 0)
        progress("spin-up", 0.5 * (st.half_revolutions + double(st.half_steps) / double(half)), c.max_spinup_revolutions,
                 double(half) * (2 * c.max_spinup_revolutions - st.half_revolutions) - double(st.half_steps));
      const std::int64_t into = std::int64_t(st.half_revolutions) * half + st.half_steps;
      if (boundary(ctl.stop_after_spinup_steps >= 0 && into >= ctl.stop_after_spinup_steps)) return false;
    }
    const int k = ++st.half_revolutions;
    const double mean = st.half_torque_sum_Nm / double(half);
    st.half_steps = 0, st.half_torque_sum_Nm = 0;
    const bool steady = k >= 2 && std::abs(mean - st.last_half_torque_Nm) <= c.torque_tolerance * std::abs(mean);
    st.last_half_torque_Nm = mean;
    progress("spin-up", 0.5 * k, c.max_spinup_revolutions, double(half) * (2 * c.max_spinup_revolutions - k));
    if (steady || 0.5 * k >= c.max_spinup_revolutions) st.phase = 1, st.steady = steady;
    if (boundary(false)) return false;
  }
  const std::int64_t steps = std::llround(c.measured_revolutions * 2 * M_PI / omega / sim.dt());
  const std::int64_t every = std::max<std::int64_t>(1, std::llround(c.sample_interval_s / sim.dt()));
  RodPointLoads<double> rec;
  double since = 0;
  auto measured_since = clock::now();
  while (st.phase == 1 && st.measured_steps < steps) {
    const std::int64_t k = ++st.measured_steps;
    const bool due = k % every == 0;
    const auto t_step = due ? clock::now() : clock::time_point{};
    sim.step(due ? &rec : nullptr);
    ++steps_run;
    st.torque_sum_Nm += sim.body_load(body).torque.z;
    since += sim.body_load(body).torque.z;
    if (!due) continue;  // (a stop or checkpoint waits for the next sample)
    detail::take_rod_sample(sim, body, c, rec, since / double(every), st);
    since = 0;
    st.sampled_steps_wall_s += std::chrono::duration<double>(clock::now() - t_step).count();
    st.measured_wall_s += since_s(measured_since);
    if (st.sample_time_s.size() % 100 == 0)
      progress("measure", double(k) / double(steps) * c.measured_revolutions, c.measured_revolutions, double(steps - k));
    if (boundary(ctl.stop_after_samples >= 0 && st.sampler.samples == ctl.stop_after_samples)) return false;
  }
  st.measured_wall_s += since_s(measured_since);
  st.wall_s += since_s(last_wall);
  st.phase = 2;
  std::fprintf(stderr, "\n");
  return true;
}

}  // namespace mixstress
