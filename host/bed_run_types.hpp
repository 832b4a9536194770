#pragma once
// What an agitated-bed run keeps and returns: its phases, time series and
// run state (what a checkpoint holds beside the simulation), the settled
// bed it started from, how the caller controls it, and its result.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "../kernels/contact_model.hpp"
#include "hare_contacts.hpp"
#include "measurement_estimators.hpp"
#include "simulation.hpp"
#include "snapshot_file.hpp"

namespace mixstress {

// The default contact model (contact.model = "linear"); the run is a
// template on the model (HertzMindlinRolling: "hertz-mindlin").
using BedModel = SpringDashpotFrictionRolling;
using BedSim = Simulation<double, BedModel>;

template <class Model, class T = double>
struct ModelTag {
  using type = Model;
  using real = T;  // the particles' floating point
};
// f(ModelTag<Model, T>{}) with the model the scene's [contact] names and
// the precision run.precision names: the one place that maps
// contact.model, contact.tangential and run.precision to types.
template <class F>
decltype(auto) with_bed_model(const HareContacts& c, F&& f, const std::string& precision = "double") {
  const auto as = [&](auto model) {
    using M = typename decltype(model)::type;
    return precision == "float" ? f(ModelTag<M, float>{}) : f(ModelTag<M, double>{});
  };
  if (c.model == kHertzMindlinModel) return as(ModelTag<HertzMindlinRolling>{});
  if (c.tangential == kSlipTangential) return as(ModelTag<SpringDashpotSlipRolling>{});
  return as(ModelTag<BedModel>{});
}

enum class BedPhase : int { spin_up = 0, measure = 1, done = 2 };
inline const char* phase_name(BedPhase p) { return p == BedPhase::spin_up ? "spin-up" : p == BedPhase::measure ? "measure" : "done"; }

struct TimeSeries {
  std::vector<double> time_s, revolution, torque_z_Nm, power_W, kinetic_energy_J, contacts, particles_lost, phase;
  template <class F>
  void for_each(F&& f) {
    f("time_s", time_s);
    f("revolution", revolution);
    f("impeller_torque_z_Nm", torque_z_Nm);
    f("impeller_power_W", power_W);
    f("kinetic_energy_J", kinetic_energy_J);
    f("contacts", contacts);
    // Always 0: a particle leaving the vessel stops the run with an error
    // naming it (Simulation::step); kept so the series says so explicitly.
    f("particles_lost", particles_lost);
    f("phase", phase);
  }
};

// Everything of the run beyond the simulation that a checkpoint must keep.
struct BedRunState {
  BedPhase phase = BedPhase::spin_up;
  double start_time_s = 0;  // simulated time when the impeller started
  double start_angle_rad = 0;
  double steady_revolution = -1;  // revolution at which the steady state was found
  double measure_start_rev = 0;
  std::vector<double> half_rev_torque;  // mean Tz of each completed half revolution
  double torque_sum = 0, torque_steps = 0;
  double next_sample_s = 0, next_snapshot_rev = 0;
  double settled_height_m = 0, settled_solid_fraction = 0;  // of the bed this run started from
  double earlier_wall_s = 0;  // wall time of the invocations before a resume (0 in checkpoints of older versions)
  // What the report says of the phases (across resumes; 0 in checkpoints of
  // older versions): wall time of settling (with the fill; 0 for a reused
  // bed), spin-up and measurement; simulated settling time and when the
  // measurement began.
  std::array<double, 3> phase_wall_s{};
  double settle_time_s = 0, measure_start_time_s = 0;
  bool settled_bed_reused = false;
  TimeSeries series;
};

struct SettledBed {
  double height_m = 0, solid_fraction = 0, settle_time_s = 0;
  double ke_per_particle_J = 0;  // when settling ended (0 for a reused bed)
  bool converged = true;         // settling ended below its kinetic-energy target, not at its time cap
  std::vector<std::string> warnings;
  bool reused = false;
  bool continued = false;    // settling went on from a partial bed
  bool interrupted = false;  // settling stopped; the partial bed is saved
  std::string file, partial_file;
};

struct BedResult;

// Called at each settling check with the simulated time and the kinetic
// energy per particle.
using SettleProgress = std::function<void(double time_s, double ke_per_particle_J)>;

template <class Model = BedModel, class T = double>
struct BedRunControl {
  std::string resume_path;      // continue from this checkpoint
  std::string checkpoint_path;  // where checkpoints go
  // A study (agitated_bed --study): the reference writes the state at the
  // start of its measurement here (the variants' common steady state); a
  // variant resumes from it with resume_key (the steady state's key, not
  // its own run's) and measures with its own settings from there.
  std::string steady_state_path, resume_key;
  std::int64_t checkpoint_every_steps = 0;  // > 0: also checkpoint on this step schedule (tests)
  std::int64_t stop_at_step = -1;           // >= 0: checkpoint and stop at this step (tests of the restart)
  const std::atomic<int>* stop = nullptr;   // set by a signal: checkpoint and return
  std::function<void(const Simulation<T, Model>&, const BedRunState&, double steps_per_s)> progress;  // called about once a second
  SettleProgress settle_progress;
  std::function<void(const std::string&)> warn;  // a warning, when it arises (also kept in BedResult::warnings)
  // Writes the results (the run file) while the simulation still exists: if
  // it fails, the end state is saved as a checkpoint, and --resume writes
  // the results without simulating again.
  std::function<void(const BedResult&)> write_result;
};

struct BedResult {
  SettledBed settled;
  BedRunState run;
  std::vector<Snapshot> snapshots;
  double wall_s = 0;
  double end_time_s = 0;  // simulated time at the end of the run
  double dt_s = 0, dt_over_tc = 0;
  std::string contact_time_pair;
  std::size_t particles = 0;
  double bed_mass_kg = 0;
  bool interrupted = false;
  // A physics error (a particle left the vessel, an overlap past its limit)
  // stopped the run: its message. The results are of what was computed.
  std::string stopped_by;
  std::vector<std::string> warnings;  // settling, overlaps, checkpoints that failed
  double mean_torque_measured_Nm = 0;
  // The deepest contact (particle-particle or wall) of the stirred run, from
  // the impeller's start: what the stiffness allowed.
  double largest_overlap_m = 0, smallest_radius_m = 0;
  std::int64_t particles_lost = 0;  // a particle leaving the vessel is an error, so 0 on success
  std::vector<Vec3<double>> final_position, final_velocity;
  std::vector<std::int32_t> final_id;
  MeasurementRecorder measurement;       // sums of every measurement system
  std::vector<SystemResult> systems;     // their reports (by the headline's estimators)
  std::vector<EstimatorRow> estimators;  // every estimator's W, largest tau_D and strain, headline first
  // Wall time of the measured steps, with and without a sampling instant
  // (stress recording + cell sums), to report what the measurement costs.
  double plain_step_s = 0, sampled_step_s = 0;
  std::int64_t plain_steps = 0, sampled_steps = 0;
  // Cost of measuring as a fraction of the mean step: the extra time of a
  // sampled step spread over the steps between samples.
  double measurement_cost_fraction() const {
    if (plain_steps == 0 || sampled_steps == 0) return 0;
    const double plain = plain_step_s / plain_steps, sampled = sampled_step_s / sampled_steps;
    const double every = double(plain_steps + sampled_steps) / double(sampled_steps);
    return (sampled - plain) / (every * plain);
  }
};

}  // namespace mixstress
