#pragma once
// The stirred part of an agitated-bed run: spin-up to a steady torque, the
// measured revolutions, then the results.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "bed_config.hpp"
#include "bed_run_state.hpp"
#include "bed_run_types.hpp"
#include "errors.hpp"
#include "measurement.hpp"
#include "snapshot_file.hpp"
#include "state_file.hpp"

namespace mixstress {

// The stirred run once the bed is ready: spin-up to a steady torque, the
// measured revolutions, the results. Each phase is a member function; what
// they share (the simulation, the run's state, the clocks) is kept here.
template <class Model, class T = double>
class BedStirring {
  using Sim = Simulation<T, Model>;

 public:
  BedStirring(const BedConfig& c, const BedRunControl<Model, T>& ctl, Sim& sim, BedResult& res, std::vector<double> measurement_state,
              std::chrono::steady_clock::time_point wall0)
      : c_(c), ctl_(ctl), sim_(sim), res_(res), st_(res.run), key_(run_key(c)), omega_(c.geometry.omega_rad_s()), wall0_(wall0) {
    const double cell_height_m = c.measurement.height_m > 0 ? c.measurement.height_m : st_.settled_height_m;
    res.measurement =
        MeasurementRecorder(measurement_systems(c.measurement, c.geometry.vessel_radius_m, cell_height_m), c.measurement.interval_deg);
    if (!measurement_state.empty()) res.measurement.restore(measurement_state);
    // (From a study's common steady state: measuring begins here.)
    else if (st_.phase == BedPhase::measure) res.measurement.start(sim.bodies()[0].angle_rad);
    // The per-face stress estimator's faces are the cells' (r, theta, z).
    sim.stress_face_basis = {T(std::cos(c.measurement.centre_deg * M_PI / 180)), T(std::sin(c.measurement.centre_deg * M_PI / 180))};
    smallest_radius_m_ = sim.smallest_radius_m();
  }

  // Steps until the measurement is done, a stop was asked for (then a
  // checkpoint is written) or a physics error stopped the run.
  void stir() {
    last_checkpoint_ = last_progress_ = phase_clock_ = std::chrono::steady_clock::now();
    // A fresh run's time so far went into the fill and settling (a resumed
    // run's, into reading its checkpoint).
    if (ctl_.resume_path.empty()) st_.phase_wall_s[0] += std::chrono::duration<double>(phase_clock_ - wall0_).count();
    steps_at_progress_ = sim_.step_count;
    while (st_.phase != BedPhase::done) {
      const bool stop = (ctl_.stop && ctl_.stop->load()) || sim_.step_count == ctl_.stop_at_step;
      if (stop && !sim_.drift_ahead()) {
        checkpoint();
        res_.interrupted = true;
        return;
      }
      if (!step_once(stop)) return;
      after_step();
    }
  }

  // The results of the measured revolutions; then the run file (through
  // the caller), or the end state kept as a checkpoint if that fails.
  void finish() {
    double sum = 0;  // mean torque over the measured revolutions (from the series)
    int n = 0;
    for (std::size_t k = 0; k < st_.series.time_s.size(); ++k)
      if (st_.series.phase[k] == double(static_cast<int>(BedPhase::measure))) {
        sum += st_.series.torque_z_Nm[k];
        ++n;
      }
    res_.mean_torque_measured_Nm = n > 0 ? sum / n : 0;
    res_.largest_overlap_m = sim_.largest_overlap_m;
    res_.smallest_radius_m = sim_.smallest_radius_m();
    res_.end_time_s = sim_.time_s;
    if (res_.measurement.sample_count() > 0) analyse_systems();  // (none when a physics error stopped the run before measuring)
    // Wall time of the whole run, across resumes.
    res_.wall_s = st_.earlier_wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    if (res_.stopped_by.empty()) sim_.require_step_end();  // (the last step read the particles: the end was due after it)
    res_.final_position = as_double(sim_.particles.position);
    res_.final_velocity = as_double(sim_.particles.velocity);
    res_.final_id = sim_.particles.id;
    if (ctl_.write_result && !res_.interrupted) write_result();
  }

  void warn(const std::string& w) {
    res_.warnings.push_back(w);
    if (ctl_.warn) ctl_.warn(w);
  }

 private:
  double revolution() const { return (sim_.bodies()[0].angle_rad - st_.start_angle_rad) / (2 * M_PI); }
  // The revolution at the end of the next step: the same arithmetic as the
  // step's turn of the impeller, so the prediction is exact.
  double revolution_after_step() const {
    const RotatingBody& b = sim_.bodies()[0];
    return (b.angle_rad + b.omega_rad_s * sim_.dt() - st_.start_angle_rad) / (2 * M_PI);
  }

  // What is read after the next step: the particles whenever anything of
  // this run will look at them (a stop, a checkpoint, a series sample, the
  // end); stresses on sampling and snapshot steps. Otherwise the stepper
  // fuses the next step's drift into this one.
  StepUse next_step_use(bool stop, bool sample_now, bool snapshot_now) const {
    const std::int64_t after = sim_.step_count + 1;
    // The end by the impeller's angle, with a margin to the safe side (the
    // step's own turn may round differently, e.g. by a fused multiply-add;
    // a step that reads needlessly costs a pass, not a result); and a run
    // so short that the step that starts measuring may also end it.
    const double rev_step = std::abs(sim_.bodies()[0].omega_rad_s) * sim_.dt() / (2 * M_PI);
    const bool end_due = (st_.phase == BedPhase::measure &&
                          revolution_after_step() >= st_.measure_start_rev + c_.revolutions - 1e-9 * std::max(1.0, c_.revolutions)) ||
                         c_.revolutions <= 2 * rev_step;
    const bool read = stop || checkpoint_waiting_ || overlap_stop_due_ || after == ctl_.stop_at_step ||
                      (ctl_.checkpoint_every_steps > 0 && after % ctl_.checkpoint_every_steps == 0) ||
                      sim_.time_s + sim_.dt() >= st_.next_sample_s || end_due || spin_up_may_end();
    return {.read_particles = read, .record_stress = sample_now || snapshot_now};
  }

  // The steady state is saved where it begins (a study's): the steps that
  // may end the spin-up (a half revolution's end, the spin-up cap) finish
  // whole, so the state after them is a state to continue from. A step
  // that reads needlessly costs a pass, not a result.
  bool spin_up_may_end() const {
    if (ctl_.steady_state_path.empty() || st_.phase != BedPhase::spin_up) return false;
    const double rev = revolution_after_step() + 1e-9;
    return rev >= 0.5 * double(st_.half_rev_torque.size() + 1) || rev >= c_.max_spinup_revolutions;
  }

  // One step with its measurement sample; false if a physics error stopped it.
  bool step_once(bool stop) {
    const double t_run = sim_.time_s - st_.start_time_s;
    sim_.bodies()[0].omega_rad_s = c_.ramp_s > 0 ? omega_ * std::min(1.0, t_run / c_.ramp_s) : omega_;
    const bool measuring = st_.phase == BedPhase::measure;
    // Contact stresses are summed only on the steps that end in a sample or a snapshot.
    snapshot_now_ = measuring && c_.snapshot_interval_rev > 0 && revolution_after_step() >= st_.next_snapshot_rev;
    const bool sample_now = measuring && sim_.step_count % static_cast<std::int64_t>(c_.measurement.sample_steps) == 0;
    const auto step0 = std::chrono::steady_clock::now();
    try {
      sim_.step(next_step_use(stop, sample_now, snapshot_now_));
    } catch (const RunError& e) {
      // A particle left the vessel (or its history overflowed): stop, and
      // let the caller write what was computed so far.
      res_.stopped_by = e.what();
      return false;
    }
    if (sample_now)
      res_.measurement.sample(
          sim_.bodies()[0].angle_rad,
          CellInputs<T>{std::int64_t(sim_.particles.size()), sim_.particles.position.data(), sim_.particles.velocity.data(),
                        sim_.particles.inv_mass.data(), sim_.contact_stress.data(), sim_.contact_stress_alternatives.data()});
    if (measuring) {
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - step0).count();
      (sample_now ? res_.sampled_step_s : res_.plain_step_s) += secs;
      ++(sample_now ? res_.sampled_steps : res_.plain_steps);
    }
    return true;
  }

  // What follows a step: the overlap guard, the steady-state test, the time
  // series, the phase changes and snapshots, checkpoints, progress.
  void after_step() {
    const BedPhase stepped = st_.phase;  // the phase the step's wall time belongs to
    const double tz = sim_.body_load(0).torque.z * vessel_factor();
    const double rev = revolution();
    if (sim_.largest_overlap_m > c_.overlap_warning * smallest_radius_m_) guard_overlap();
    track_torque(tz, rev);
    if (sim_.time_s >= st_.next_sample_s) record_series(tz, rev);
    if (st_.phase == BedPhase::spin_up && rev >= c_.max_spinup_revolutions) {
      st_.steady_revolution = -rev;  // negative: the steady state was not reached
      begin_measuring(rev);
    }
    if (st_.phase == BedPhase::measure) {
      if (snapshot_now_) {
        res_.snapshots.push_back({sim_.time_s, rev, sim_.bodies()[0].angle_rad, as_double(sim_.particles.position),
                                  as_double(sim_.particles.velocity), as_double(sim_.particles.angular_velocity),
                                  as_double(sim_.particles.radius), sim_.particles.id, as_double(sim_.contact_stress)});
        st_.next_snapshot_rev += c_.snapshot_interval_rev;
      }
      if (rev >= st_.measure_start_rev + c_.revolutions) st_.phase = BedPhase::done;
    }
    if (stepped == BedPhase::spin_up && st_.phase != BedPhase::spin_up && !ctl_.steady_state_path.empty()) save_steady_state();
    const auto now = std::chrono::steady_clock::now();
    st_.phase_wall_s[stepped == BedPhase::spin_up ? 1 : 2] += std::chrono::duration<double>(now - phase_clock_).count();
    phase_clock_ = now;
    checkpoint_if_due(now);
    if (ctl_.progress && std::chrono::duration<double>(now - last_progress_).count() >= 1.0) {
      const double rate = double(sim_.step_count - steps_at_progress_) / std::chrono::duration<double>(now - last_progress_).count();
      ctl_.progress(sim_, st_, rate);
      last_progress_ = now;
      steps_at_progress_ = sim_.step_count;
    }
  }

  // Half-revolution means of the torque decide the steady state.
  void track_torque(double tz, double rev) {
    st_.torque_sum += tz;
    st_.torque_steps += 1;
    if (rev < 0.5 * double(st_.half_rev_torque.size() + 1)) return;
    st_.half_rev_torque.push_back(st_.torque_sum / st_.torque_steps);
    st_.torque_sum = st_.torque_steps = 0;
    const std::size_t k = st_.half_rev_torque.size();
    // The first half revolution is the start-up transient: compare from the
    // second and third on.
    const auto& h = st_.half_rev_torque;
    const bool agree = k >= 3 && std::abs(h[k - 1] - h[k - 2]) <= c_.steady_tolerance * std::max(std::abs(h[k - 1]), std::abs(h[k - 2]));
    if (st_.phase == BedPhase::spin_up && agree) {
      st_.steady_revolution = rev;
      begin_measuring(rev);
    }
  }

  void record_series(double tz, double rev) {
    TimeSeries& s = st_.series;
    s.time_s.push_back(sim_.time_s);
    s.revolution.push_back(rev);
    s.torque_z_Nm.push_back(tz);
    s.power_W.push_back(-tz * sim_.bodies()[0].omega_rad_s);
    s.kinetic_energy_J.push_back(sim_.kinetic_energy() * vessel_factor());
    s.contacts.push_back(double(sim_.vessel_pair_contacts()) + double(sim_.wall_contacts()) * vessel_factor());
    s.particles_lost.push_back(0);
    s.phase.push_back(double(static_cast<int>(st_.phase)));
    st_.next_sample_s += c_.sample_interval_s;
  }

  void begin_measuring(double rev) {
    st_.phase = BedPhase::measure;
    st_.measure_start_rev = rev;
    st_.measure_start_time_s = sim_.time_s;
    st_.next_snapshot_rev = rev;
    res_.measurement.start(sim_.bodies()[0].angle_rad);
  }

  void checkpoint() {
    if (ctl_.checkpoint_path.empty()) return;
    save_run_state(ctl_.checkpoint_path, key_);
  }

  // The state where the measurement begins, for a study's variants (under
  // the steady state's key: any variant that measures differently may
  // continue from it). The step that began it finished whole (spin_up_may_end).
  void save_steady_state() {
    if (sim_.drift_ahead()) throw RunError("internal: the steady state is not at a step's end; it cannot be saved for the study");
    save_run_state(ctl_.steady_state_path, steady_state_key(c_));
  }

  void save_run_state(const std::string& path, const std::string& key) {
    save_state(sim_, path, key, [&](h5::File& f) {
      detail::write_run_state(f, st_);
      write_snapshots(f, "run/snapshots", res_.snapshots);
      f.write("run/measurement_state", res_.measurement.state());
      f.write_scalar<double>("run/wall_s",
                             st_.earlier_wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count());
    });
  }

  // On its step schedule or every checkpoint_minutes; one that falls due
  // half a step ahead waits for the next step (which then reads the state).
  void checkpoint_if_due(std::chrono::steady_clock::time_point now) {
    if (!(checkpoint_waiting_ || (ctl_.checkpoint_every_steps > 0 && sim_.step_count % ctl_.checkpoint_every_steps == 0) ||
          std::chrono::duration<double>(now - last_checkpoint_).count() > 60 * c_.checkpoint_minutes))
      return;
    checkpoint_waiting_ = sim_.drift_ahead();
    if (checkpoint_waiting_) return;
    // A periodic checkpoint that cannot be written (a full disk) must not
    // kill a run whose results may still fit: a warning, and on. Named
    // once; then tried on schedule, and its return is named too.
    try {
      checkpoint();
      if (checkpoints_failed_ > 0)
        warn(fmt::format("the periodic checkpoint is written again, after {} that could not be", checkpoints_failed_));
      checkpoints_failed_ = 0;
    } catch (const std::exception& e) {
      if (checkpoints_failed_++ == 0)
        warn(fmt::format("the periodic checkpoint could not be written ({}); the run goes on, trying again every {:g} min", e.what(),
                         c_.checkpoint_minutes));
    }
    last_checkpoint_ = now;
  }

  // The overlap guard: a contact deeper than the warning level is named once
  // (time and place); one deeper than the error level stops the run after a
  // checkpoint.
  void guard_overlap() {
    const double rel = sim_.largest_overlap_m / smallest_radius_m_;
    if (rel <= c_.overlap_warning || (overlap_warned_ && rel <= c_.overlap_error)) return;
    const auto d = sim_.deepest_contact();
    const std::string where = fmt::format(
        "an overlap of {:.3g} of the smallest radius ({:.3g} mm) at t = {:.5g} s, revolution {:.3f}; deepest now: particle {} at "
        "(r, theta, z) = ({:.1f} mm, {:.0f} deg, {:.1f} mm) against {}, {:.3g} of its radius",
        rel, sim_.largest_overlap_m * 1e3, sim_.time_s, revolution(), d.id, std::hypot(d.position_m.x, d.position_m.y) * 1e3,
        std::atan2(d.position_m.y, d.position_m.x) * 180 / M_PI, d.position_m.z * 1e3, d.partner, d.relative);
    if (rel > c_.overlap_error) {
      if (sim_.drift_ahead()) {
        overlap_stop_due_ = true;  // the checkpoint needs a whole step: after the next one, which reads the state
        return;
      }
      std::string saved;
      if (!ctl_.checkpoint_path.empty()) {
        checkpoint();
        saved = "; checkpoint written to " + ctl_.checkpoint_path;
      }
      throw RunError(
          fmt::format("{}, beyond guard.overlap_error = {:g}: the contacts are too soft or the time step too long for this "
                      "scene, or particles are wedged (see the clearance warnings){}",
                      where, c_.overlap_error, saved));
    }
    warn(fmt::format("{}, beyond guard.overlap_warning = {:g}: check the stiffness, the time step and the clearances", where,
                     c_.overlap_warning));
    overlap_warned_ = true;
  }

  void analyse_systems() {
    for (int s = 0; s < int(res_.measurement.systems().size()); ++s) {
      res_.systems.push_back(analyse(res_.measurement, s, omega_, c_.measurement.law, c_.measurement.estimator));
      const SystemResult& r = res_.systems.back();
      if (std::all_of(r.cell_particles_mean.begin(), r.cell_particles_mean.end(), [](double particles) { return particles == 0; }))
        warn(
            fmt::format("measurement system {} ({:g} deg, {} divisions) held no particle in any cell: its W is 0 (cells {:.3g} mm "
                        "high; measurement.height_mm)",
                        s, r.system.sector_deg, r.system.divisions, r.system.height_m * 1e3));
    }
    res_.estimators = estimator_rows(res_.measurement, omega_, c_.measurement.law, c_.measurement.estimator);
  }

  // Keeps what was computed if the run file cannot be written: the end
  // state as a checkpoint, from which --resume writes the results without
  // simulating again.
  void write_result() {
    try {
      ctl_.write_result(res_);
    } catch (const std::exception& e) {
      std::string kept = "nothing could be saved";
      if (!ctl_.checkpoint_path.empty() && res_.stopped_by.empty()) {
        try {
          checkpoint();
          kept = fmt::format("the finished run is saved in {}: make room, then --resume {} writes the results without simulating again",
                             ctl_.checkpoint_path, ctl_.checkpoint_path);
        } catch (const std::exception& e2) {
          kept = std::filesystem::exists(ctl_.checkpoint_path)
                     ? fmt::format(
                           "the end state could not be saved either ({}); the last checkpoint {} is kept: make room, then "
                           "--resume {} continues from it",
                           e2.what(), ctl_.checkpoint_path, ctl_.checkpoint_path)
                     : fmt::format("the end state could not be saved either ({})", e2.what());
        }
      }
      throw IoError(fmt::format("{}; {}", e.what(), kept));
    }
  }

  // The whole vessel's sums from the simulated part's (2 for a half vessel).
  double vessel_factor() const { return sim_.half_turn_periodic() ? 2.0 : 1.0; }

  const BedConfig& c_;
  const BedRunControl<Model, T>& ctl_;
  Sim& sim_;
  BedResult& res_;
  BedRunState& st_;
  const std::string key_;
  const double omega_;
  double smallest_radius_m_ = 0;
  const std::chrono::steady_clock::time_point wall0_;  // when this invocation began
  std::chrono::steady_clock::time_point last_checkpoint_, last_progress_;
  std::chrono::steady_clock::time_point phase_clock_;  // where the phases' wall time was last charged
  std::int64_t steps_at_progress_ = 0;
  bool snapshot_now_ = false;  // the step just taken ends in a snapshot
  bool overlap_warned_ = false, overlap_stop_due_ = false;
  bool checkpoint_waiting_ = false;  // a timed checkpoint fell due half a step ahead: after the next step
  int checkpoints_failed_ = 0;       // periodic checkpoints in a row that could not be written
};

}  // namespace mixstress
