#pragma once
// The agitated-bed run: fill (or reuse a settled bed), spin up until the
// impeller torque is in a cyclic steady state, then measure a number of
// revolutions, sampling time series and particle snapshots. Checkpoints carry
// the simulation and this run's own state, so a resumed run ends bitwise like
// an uninterrupted one.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bed_config.hpp"
#include "bed_fill.hpp"
#include "bed_geometry.hpp"
#include "hare_materials.hpp"
#include "measurement.hpp"
#include "mixer_scene.hpp"
#include "simulation.hpp"
#include "snapshot_file.hpp"
#include "state_file.hpp"

namespace mixstress {

using BedModel = SpringDashpotFrictionRolling;
using BedSim = Simulation<double, BedModel>;

enum class BedPhase : int { spin_up = 0, measure = 1, done = 2 };
inline const char* phase_name(BedPhase p) { return p == BedPhase::spin_up ? "spin-up" : p == BedPhase::measure ? "measure" : "done"; }

struct TimeSeries {
  std::vector<double> time_s, revolution, torque_z_Nm, power_W, kinetic_energy_J, contacts, particles_lost, phase;
  template <class F>
  void for_each(F&& f) {
    f("time_s", time_s); f("revolution", revolution); f("impeller_torque_z_Nm", torque_z_Nm); f("impeller_power_W", power_W);
    f("kinetic_energy_J", kinetic_energy_J); f("contacts", contacts);
    // Always 0: a particle leaving the vessel stops the run with an error
    // naming it (Simulation::step); kept so the series says so explicitly.
    f("particles_lost", particles_lost);
    f("phase", phase);
  }
};

// Everything of the run beyond the simulation that a checkpoint must keep.
struct BedRunState {
  BedPhase phase = BedPhase::spin_up;
  double start_time_s = 0;        // simulated time when the impeller started
  double start_angle_rad = 0;
  double steady_revolution = -1;  // revolution at which the steady state was found
  double measure_start_rev = 0;
  std::vector<double> half_rev_torque;  // mean Tz of each completed half revolution
  double torque_sum = 0, torque_steps = 0;
  double next_sample_s = 0, next_snapshot_rev = 0;
  double settled_height_m = 0, settled_solid_fraction = 0;  // of the bed this run started from
  double earlier_wall_s = 0;      // wall time of the invocations before a resume (0 in checkpoints of older versions)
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

struct BedRunControl {
  std::string resume_path;                 // continue from this checkpoint
  std::string checkpoint_path;             // where checkpoints go
  std::int64_t checkpoint_every_steps = 0; // > 0: also checkpoint on this step schedule (tests)
  std::int64_t stop_at_step = -1;          // >= 0: checkpoint and stop at this step (tests of the restart)
  const std::atomic<int>* stop = nullptr;  // set by a signal: checkpoint and return
  std::function<void(const BedSim&, const BedRunState&, double steps_per_s)> progress;  // called about once a second
  std::function<void(const BedSim&, double ke_per_particle_J)> settle_progress;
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
  std::vector<SystemResult> systems;     // their reports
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

// Beyond this, memory and time: refused before filling.
inline constexpr double kMaxBedParticles = 5e6;
// A run longer than this many steps is refused (about a week at a few
// thousand steps a second): an input mistake, not a run anyone waits for.
inline constexpr double kMaxRunSteps = 1e9;

// Solid fractions a settled bed of spheres can have, as measure_bed counts
// it (the impeller's volume is not taken from the annulus, so a little low).
inline constexpr double kSolidFractionMin = 0.2, kSolidFractionMax = 0.75;

// A run the user would not wait for is an input mistake: refused.
inline void check_run_length(const BedConfig& c, double dt_s) {
  const double longest_s = c.settle_max_s + c.ramp_s + (c.max_spinup_revolutions + c.revolutions) * 60 / c.geometry.rpm;
  if (longest_s / dt_s > kMaxRunSteps)
    throw InputError(fmt::format("the run could take {:.3g} steps ({:.3g} s of settling, ramp, spin-up and measurement at dt = {:.3g} s), "
                                 "more than {:g}: a longer time step, a higher speed or fewer revolutions",
                                 longest_s / dt_s, longest_s, dt_s, kMaxRunSteps));
}

// The checks that need more than one input, before any work: the sizes, the
// measurement systems, and a bed that can settle in the time allowed.
inline void validate_bed_config(const BedConfig& c) {
  c.sizes.validate();
  validate(c.measurement);
  // The loose fill starts as high as bed_domain_top; a bed whose particles
  // need longer than the settling cap to fall from there cannot settle.
  const double top_m = bed_domain_top(c), fall_s = std::sqrt(2 * top_m / 9.81);
  if (fall_s > 0.8 * c.settle_max_s)
    throw InputError(fmt::format("bed.mass_kg = {:g} kg of {:g} mm particles: the loose fill reaches {:.3g} m, and a fall from there "
                                 "takes {:.2g} s, too long for settle.max_time_s = {:g} s: a smaller bed, or a longer settling",
                                 c.bed_mass_kg, c.sizes.median_diameter_m * 1e3, top_m, fall_s, c.settle_max_s));
  const double particles = expected_particle_count(c);
  if (particles > kMaxBedParticles)
    throw InputError(fmt::format("bed.mass_kg = {:g} kg of {:g} mm particles makes about {:.3g} particles, more than the {:g} this "
                                 "program takes: larger particles or a smaller bed",
                                 c.bed_mass_kg, c.sizes.median_diameter_m * 1e3, particles, kMaxBedParticles));
  if (c.geometry.blade_top_m >= top_m)
    throw InputError(fmt::format("impeller.blade_top_mm = {:g} mm lies above the simulated space, which ends at {:.4g} mm above the base",
                                 c.geometry.blade_top_m * 1e3, top_m * 1e3));
  const double measured_s = c.revolutions * 60 / c.geometry.rpm;
  if (c.sample_interval_s > measured_s / 10)
    throw InputError(fmt::format("output.sample_interval_s = {:g} s leaves fewer than 10 samples of the torque in the {:.3g} s of the "
                                 "measured revolutions (time.revolutions = {:g} at {:g} rpm)",
                                 c.sample_interval_s, measured_s, c.revolutions, c.geometry.rpm));
  if (c.dt_s > 0) check_run_length(c, c.dt_s);
  if (!(c.overlap_warning < c.overlap_error))
    throw InputError(fmt::format("guard.overlap_warning = {:g} must be below guard.overlap_error = {:g}", c.overlap_warning, c.overlap_error));
}

// What the scene's inputs let happen that a user should know before the run:
// gaps that pinch or wedge particles, and friction high enough to lock a
// sphere between a blade and the base. The impeller turns at its set speed
// whatever the load, so a locked sphere is pressed ever deeper (the overlap
// guard stops such a run): a sphere pushed along the base by a blade face
// needs mu m g / (1 - mu), which has no solution at mu >= 1, and the corners
// of the blades lock it from about 0.8.
inline std::vector<std::string> scene_warnings(const BedConfig& c) {
  auto w = clearance_warnings(bed_geometry(c), 0.5 * c.sizes.d_min(), c.sizes.d_max());
  if (c.contacts.sliding_friction >= 0.8)
    w.push_back(fmt::format("contact.sliding_friction = {:g}: from about 0.8 (and always from 1) a sphere pushed by a blade along the "
                            "base locks, and the blade, turning at its set speed, crushes it; expect the overlap guard to stop the run",
                            c.contacts.sliding_friction));
  return w;
}

inline MixerScene bed_scene(const BedConfig& c) {
  MixerScene s;
  s.geometry = bed_geometry(c);
  s.contacts = c.contacts;
  s.settings.dt_s = c.dt_s;
  if (c.dt_s <= 0) {
    if (c.dt_over_tc <= 0) throw InputError("time.dt_s = 0 needs time.dt_over_tc > 0");
    s.settings.dt_fraction_of_contact_time = c.dt_over_tc;
  }
  s.settings.force_dt = c.force_dt != 0;
  set_mixer_domain(s, c.sizes.d_max());
  return s;
}

inline void build_bed_scene(BedSim& sim, const BedConfig& c) { build_mixer_scene(sim, bed_scene(c)); }

// Bed height: the solid fraction is measured in horizontal slices one median
// diameter thick (particle volume by centre, annulus between impeller core and
// vessel); the bulk value is the mean over the slices from 2 d to half of the
// highest centre; the height is where the slice value falls to half the bulk,
// interpolated. The solid fraction is the solid volume over the annulus
// volume up to that height.
inline void measure_bed(const BedSim& sim, const BedConfig& c, SettledBed& out) {
  const double R = c.geometry.vessel_radius_m, ri = c.geometry.inner_radius_m(), dz = c.sizes.median_diameter_m;
  const double area = M_PI * (R * R - ri * ri);
  double zmax = 0, solid = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) zmax = std::max(zmax, sim.particles.position[i].z);
  const int slices = static_cast<int>(zmax / dz) + 2;
  std::vector<double> vol(slices, 0);
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const double r = sim.particles.radius[i], v = 4.0 / 3.0 * M_PI * r * r * r;
    vol[std::min(slices - 1, static_cast<int>(sim.particles.position[i].z / dz))] += v;
    solid += v;
  }
  double bulk = 0;
  int nb = 0;
  for (int k = 2; (k + 1) * dz <= 0.5 * zmax; ++k) { bulk += vol[k] / (area * dz); ++nb; }
  bulk = nb > 0 ? bulk / nb : solid / (area * zmax);
  out.height_m = zmax;
  for (int k = 2; k < slices; ++k) {
    const double phi = vol[k] / (area * dz), prev = vol[k - 1] / (area * dz);
    if (phi < 0.5 * bulk) {
      const double f = prev > phi ? (prev - 0.5 * bulk) / (prev - phi) : 0;
      out.height_m = (k - 0.5 + f) * dz;  // between the slice centres
      break;
    }
  }
  out.solid_fraction = solid / (area * out.height_m);
}

// Why a bed is not a settled bed in this vessel ("" if it is): a particle
// outside the vessel, or a solid fraction no packing of spheres has (a bed
// still falling, a file that was tampered with).
inline std::string settled_bed_problem(const BedSim& sim, const BedConfig& c, const SettledBed& b) {
  const double R = c.geometry.vessel_radius_m;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const Vec3<double> x = sim.particles.position[i];
    const double r = sim.particles.radius[i], rho = std::hypot(x.x, x.y);
    if (!(rho + 0.75 * r <= R && x.z >= 0.25 * r))
      return fmt::format("particle {} at (r, z) = ({:.4g}, {:.4g}) mm is outside the vessel (R = {:.4g} mm)", sim.particles.id[i],
                         rho * 1e3, x.z * 1e3, R * 1e3);
  }
  // (A bed a few diameters deep or less has no bulk to measure.)
  if (b.height_m > 3 * c.sizes.median_diameter_m && !(b.solid_fraction >= kSolidFractionMin && b.solid_fraction <= kSolidFractionMax))
    return fmt::format("solid fraction {:.3g} (bed height {:.4g} mm) is outside [{}, {}], where settled beds of spheres lie",
                       b.solid_fraction, b.height_m * 1e3, kSolidFractionMin, kSolidFractionMax);
  return {};
}

// A digest of the particles' positions as saved: a settled bed whose
// positions were edited after it was settled (its HDF5 checksums then still
// hold) is not reused.
inline std::uint64_t position_digest(const std::vector<Vec3<double>>& x) {
  return fnv1a(std::string(reinterpret_cast<const char*>(x.data()), x.size() * sizeof(Vec3<double>)));
}

// Fills and settles, or loads the settled bed saved by an earlier run with the
// same inputs (the file name carries a hash of them; the key inside is
// compared in full). A settling stopped by stop() is saved beside it as
// settled-<hash>.partial.h5 and continued by the next run with these inputs.
inline SettledBed settled_bed(BedSim& sim, const BedConfig& c, const std::function<void(const BedSim&, double)>& progress = nullptr,
                              const std::function<bool()>& stop = nullptr) {
  SettledBed out;
  const std::string key = settled_bed_key(c), partial_key = key + " partial";
  std::filesystem::create_directories(c.settled_dir);
  const std::string stem = fmt::format("settled-{:016x}", fnv1a(key));
  out.file = (std::filesystem::path(c.settled_dir) / (stem + ".h5")).string();
  out.partial_file = (std::filesystem::path(c.settled_dir) / (stem + ".partial.h5")).string();
  if (state_key(out.file) == key) {
    // (The digest is of the positions as the file holds them: loading may
    // reorder the particles.)
    std::uint64_t stored_digest = 0, file_digest = 1;
    std::string why;
    try {
      load_state(sim, out.file, key, [&](const h5::File& f) {
        if (f.has("settled/position_digest")) stored_digest = f.read_scalar<std::uint64_t>("settled/position_digest");
        std::vector<Vec3<double>> x(sim.particles.size());
        f.read("particles/position", &x.data()->x, x.size(), 3);
        file_digest = position_digest(x);
      });
      measure_bed(sim, c, out);
      why = settled_bed_problem(sim, c, out);
      if (why.empty() && stored_digest != file_digest) why = "its particle positions were changed after it was settled";
    } catch (const InputError& e) {
      why = e.what();  // a corrupt file: a cache, so settle again
    }
    if (why.empty()) {
      out.reused = true;
      return out;
    }
    out.warnings.push_back(fmt::format("the saved bed {} is not a settled bed ({}): settling anew", out.file, why));
    sim = BedSim(3);
    build_bed_scene(sim, c);
  }
  {
    if (state_key(out.partial_file) == partial_key) {
      load_state(sim, out.partial_file, partial_key);
      out.continued = true;
    } else {
      const auto diameters = draw_diameters(c.sizes, c.contacts.density_kg_m3, c.bed_mass_kg, 0, std::uint64_t(c.seed));
      fill_mixer(sim, bed_scene(c), diameters, std::uint64_t(c.seed));
      sim.prepare();  // (a loaded state is ready as saved: preparing again would change the rebuild schedule)
    }
    const SettleReport st = settle<double, BedModel>(sim, c.settle_ke_J, c.settle_max_s, 2000, progress, 0.0, stop);
    out.settle_time_s = st.time_s;
    out.ke_per_particle_J = st.ke_per_particle_J;
    out.converged = st.converged;
    if (st.interrupted) {
      save_state(sim, out.partial_file, partial_key);
      out.interrupted = true;
      return out;
    }
    if (!st.converged) {
      // Not settled at all: still moving with more than the energy of a fall
      // through one median diameter.
      double mass = 0;
      for (std::size_t i = 0; i < sim.particles.size(); ++i) mass += 1 / sim.particles.inv_mass[i];
      const double fall_J = mass / double(sim.particles.size()) * 9.81 * c.sizes.median_diameter_m;
      const std::string what = fmt::format(
          "settling stopped at its time cap settle.max_time_s = {:g} s with a kinetic energy of {:.3g} J per particle, above its "
          "target settle.ke_per_particle_J = {:.3g} J",
          c.settle_max_s, st.ke_per_particle_J, c.settle_ke_J);
      if (st.ke_per_particle_J > fall_J)
        throw RunError(fmt::format("the bed did not settle: {} and above a fall through one diameter ({:.3g} J): raise "
                                   "settle.max_time_s",
                                   what, fall_J));
      out.warnings.push_back(what + "; the bed is taken as settled");
    }
    measure_bed(sim, c, out);
    if (const std::string why = settled_bed_problem(sim, c, out); !why.empty())
      throw RunError(fmt::format("the bed did not settle into the vessel: {}", why));
    // The settled bed starts at t = 0 for every run that reuses it.
    save_state(sim, out.file, key, [&](h5::File& f) {
      f.group("settled");
      f.write_scalar<std::uint64_t>("settled/position_digest", position_digest(sim.particles.position));
    });
    std::filesystem::remove(out.partial_file);
  }
  return out;
}

inline std::string run_key(const BedConfig& c) {
  std::string key = "agitated-bed run v1";
  BedConfig copy = c;
  for (const auto& p : bed_params())
    if (p.key != "threads" && p.key != "checkpoint_minutes" && p.section != "guard") key += fmt::format(" {}.{}={}", p.section, p.key, p.ref(copy));
  for (double v : c.measurement.sectors_deg) key += fmt::format(" sector={}", v);
  for (double v : c.measurement.divisions) key += fmt::format(" divisions={}", v);
  return key + " blade=" + c.blade;
}

namespace detail {
inline void write_run_state(h5::File& f, const BedRunState& s) {
  f.group("run");
  f.write_scalar<std::int32_t>("run/phase", static_cast<std::int32_t>(s.phase));
  for (auto [name, v] : {std::pair{"start_time_s", s.start_time_s}, {"start_angle_rad", s.start_angle_rad},
                         {"steady_revolution", s.steady_revolution}, {"measure_start_rev", s.measure_start_rev},
                         {"torque_sum", s.torque_sum}, {"torque_steps", s.torque_steps}, {"next_sample_s", s.next_sample_s},
                         {"next_snapshot_rev", s.next_snapshot_rev}, {"settled_height_m", s.settled_height_m}, {"settled_solid_fraction", s.settled_solid_fraction}})
    f.write_scalar<double>(std::string("run/") + name, v);
  f.write("run/half_rev_torque", s.half_rev_torque);
  f.group("run/series");
  TimeSeries series = s.series;
  series.for_each([&](const char* name, std::vector<double>& v) { f.write(std::string("run/series/") + name, v); });
}
inline void read_run_state(const h5::File& f, BedRunState& s) {
  s.phase = static_cast<BedPhase>(f.read_scalar<std::int32_t>("run/phase"));
  for (auto [name, v] : {std::pair{"start_time_s", &s.start_time_s}, {"start_angle_rad", &s.start_angle_rad},
                         {"steady_revolution", &s.steady_revolution}, {"measure_start_rev", &s.measure_start_rev},
                         {"torque_sum", &s.torque_sum}, {"torque_steps", &s.torque_steps}, {"next_sample_s", &s.next_sample_s},
                         {"next_snapshot_rev", &s.next_snapshot_rev}, {"settled_height_m", &s.settled_height_m}, {"settled_solid_fraction", &s.settled_solid_fraction}})
    *v = f.read_scalar<double>(std::string("run/") + name);
  s.half_rev_torque.resize(f.rows("run/half_rev_torque"));
  f.read("run/half_rev_torque", s.half_rev_torque.data(), s.half_rev_torque.size());
  s.series.for_each([&](const char* name, std::vector<double>& v) {
    const std::string path = std::string("run/series/") + name;
    v.resize(f.rows(path));
    f.read(path, v.data(), v.size());
  });
}
}  // namespace detail

// The stirred run once the bed is ready: spin-up to a steady torque, the
// measured revolutions, the results. Each phase is a member function; what
// they share (the simulation, the run's state, the clocks) is kept here.
class BedStirring {
 public:
  BedStirring(const BedConfig& c, const BedRunControl& ctl, BedSim& sim, BedResult& res, std::vector<double> measurement_state,
              std::chrono::steady_clock::time_point wall0)
      : c_(c), ctl_(ctl), sim_(sim), res_(res), st_(res.run), key_(run_key(c)), omega_(c.geometry.omega_rad_s()), wall0_(wall0) {
    const double cell_height_m = c.measurement.height_m > 0 ? c.measurement.height_m : st_.settled_height_m;
    res.measurement =
        MeasurementRecorder(measurement_systems(c.measurement, c.geometry.vessel_radius_m, cell_height_m), c.measurement.interval_deg);
    if (!measurement_state.empty()) res.measurement.restore(measurement_state);
    smallest_radius_m_ = sim.smallest_radius_m();
  }

  // Steps until the measurement is done, a stop was asked for (then a
  // checkpoint is written) or a physics error stopped the run.
  void stir() {
    last_checkpoint_ = last_progress_ = std::chrono::steady_clock::now();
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
    if (res_.measurement.sample_count() > 0) analyse_systems();  // (none when a physics error stopped the run before measuring)
    // Wall time of the whole run, across resumes.
    res_.wall_s = st_.earlier_wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    if (res_.stopped_by.empty()) sim_.require_step_end();  // (the last step read the particles: the end was due after it)
    res_.final_position = sim_.particles.position;
    res_.final_velocity = sim_.particles.velocity;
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
                      sim_.time_s + sim_.dt() >= st_.next_sample_s || end_due;
    return {.read_particles = read, .record_stress = sample_now || snapshot_now};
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
      res_.measurement.sample(sim_.bodies()[0].angle_rad, std::int64_t(sim_.particles.size()), sim_.particles.position.data(),
                              sim_.particles.velocity.data(), sim_.particles.inv_mass.data(), sim_.contact_stress.data());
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
    const double tz = sim_.body_load(0).torque.z;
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
        res_.snapshots.push_back({sim_.time_s, rev, sim_.bodies()[0].angle_rad, sim_.particles.position, sim_.particles.velocity,
                                  sim_.particles.angular_velocity, sim_.particles.radius, sim_.particles.id, sim_.contact_stress});
        st_.next_snapshot_rev += c_.snapshot_interval_rev;
      }
      if (rev >= st_.measure_start_rev + c_.revolutions) st_.phase = BedPhase::done;
    }
    const auto now = std::chrono::steady_clock::now();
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
    s.kinetic_energy_J.push_back(sim_.kinetic_energy());
    s.contacts.push_back(double(sim_.pair_contacts + sim_.wall_contacts()));
    s.particles_lost.push_back(0);
    s.phase.push_back(double(static_cast<int>(st_.phase)));
    st_.next_sample_s += c_.sample_interval_s;
  }

  void begin_measuring(double rev) {
    st_.phase = BedPhase::measure;
    st_.measure_start_rev = rev;
    st_.next_snapshot_rev = rev;
    res_.measurement.start(sim_.bodies()[0].angle_rad);
  }

  void checkpoint() {
    if (ctl_.checkpoint_path.empty()) return;
    save_state(sim_, ctl_.checkpoint_path, key_, [&](h5::File& f) {
      detail::write_run_state(f, st_);
      write_snapshots(f, "run/snapshots", res_.snapshots);
      f.write("run/measurement_state", res_.measurement.state());
      f.write_scalar<double>("run/wall_s", st_.earlier_wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count());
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
      if (checkpoints_failed_ > 0) warn(fmt::format("the periodic checkpoint is written again, after {} that could not be", checkpoints_failed_));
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
      throw RunError(fmt::format("{}, beyond guard.overlap_error = {:g}: the contacts are too soft or the time step too long for this "
                                 "scene, or particles are wedged (see the clearance warnings){}",
                                 where, c_.overlap_error, saved));
    }
    warn(fmt::format("{}, beyond guard.overlap_warning = {:g}: check the stiffness, the time step and the clearances", where,
                     c_.overlap_warning));
    overlap_warned_ = true;
  }

  void analyse_systems() {
    for (int s = 0; s < int(res_.measurement.systems().size()); ++s) {
      res_.systems.push_back(analyse(res_.measurement, s, omega_, c_.measurement.law));
      const SystemResult& r = res_.systems.back();
      if (std::all_of(r.cell_particles_mean.begin(), r.cell_particles_mean.end(), [](double particles) { return particles == 0; }))
        warn(fmt::format("measurement system {} ({:g} deg, {} divisions) held no particle in any cell: its W is 0 (cells {:.3g} mm "
                         "high; measurement.height_mm)",
                         s, r.system.sector_deg, r.system.divisions, r.system.height_m * 1e3));
    }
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
                     ? fmt::format("the end state could not be saved either ({}); the last checkpoint {} is kept: make room, then "
                                   "--resume {} continues from it",
                                   e2.what(), ctl_.checkpoint_path, ctl_.checkpoint_path)
                     : fmt::format("the end state could not be saved either ({})", e2.what());
        }
      }
      throw IoError(fmt::format("{}; {}", e.what(), kept));
    }
  }

  const BedConfig& c_;
  const BedRunControl& ctl_;
  BedSim& sim_;
  BedResult& res_;
  BedRunState& st_;
  const std::string key_;
  const double omega_;
  double smallest_radius_m_ = 0;
  const std::chrono::steady_clock::time_point wall0_;  // when this invocation began
  std::chrono::steady_clock::time_point last_checkpoint_, last_progress_;
  std::int64_t steps_at_progress_ = 0;
  bool snapshot_now_ = false;       // the step just taken ends in a snapshot
  bool overlap_warned_ = false, overlap_stop_due_ = false;
  bool checkpoint_waiting_ = false;  // a timed checkpoint fell due half a step ahead: after the next step
  int checkpoints_failed_ = 0;       // periodic checkpoints in a row that could not be written
};

// The bed to stir: the settled bed (filled and settled, or reused) at t = 0,
// or the state of a checkpoint. Returns the measurement sums to restore (a
// checkpoint's), or nullopt if settling was interrupted.
inline std::optional<std::vector<double>> bed_to_stir(BedSim& sim, const BedConfig& c, const BedRunControl& ctl, BedResult& res) {
  BedRunState& st = res.run;
  std::vector<double> measurement_state;
  if (!ctl.resume_path.empty()) {
    load_state(sim, ctl.resume_path, run_key(c), [&](const h5::File& f) {
      detail::read_run_state(f, st);
      read_snapshots(f, "run/snapshots", res.snapshots);
      st.earlier_wall_s = f.has("run/wall_s") ? f.read_scalar<double>("run/wall_s") : 0.0;
      measurement_state.resize(f.rows("run/measurement_state"));
      f.read("run/measurement_state", measurement_state.data(), measurement_state.size());
    });
    res.settled.reused = true;
    res.settled.height_m = st.settled_height_m;
    res.settled.solid_fraction = st.settled_solid_fraction;
    return measurement_state;
  }
  res.settled = settled_bed(sim, c, ctl.settle_progress, [&] { return ctl.stop && ctl.stop->load() != 0; });
  for (const auto& w : res.settled.warnings) {
    res.warnings.push_back(w);
    if (ctl.warn) ctl.warn(w);
  }
  if (res.settled.interrupted) return std::nullopt;
  sim.time_s = 0;
  sim.step_count = 0;
  sim.largest_overlap_m = 0;  // the stirred run's, not the settling's
  st.start_time_s = sim.time_s;
  st.start_angle_rad = sim.bodies()[0].angle_rad;
  st.settled_height_m = res.settled.height_m;
  st.settled_solid_fraction = res.settled.solid_fraction;
  return measurement_state;
}

// Checks that need the time step, known only once the bed is ready.
inline void check_with_time_step(const BedConfig& c, const BedSim& sim) {
  check_run_length(c, sim.dt());  // (for time.dt_over_tc)
  // Every measurement interval must hold sampling instants.
  const double steps_per_interval = c.measurement.interval_deg / 360 * 60 / c.geometry.rpm / sim.dt();
  if (c.measurement.sample_steps > steps_per_interval)
    throw InputError(fmt::format("measurement.sample_steps = {:g} steps is more than the {:.0f} steps of one measurement interval "
                                 "({:g} deg at {:g} rpm, dt = {:.3g} s): the intervals would hold no sampling instant",
                                 c.measurement.sample_steps, steps_per_interval, c.measurement.interval_deg, c.geometry.rpm, sim.dt()));
}

// The whole run: the bed, the stirring, the results.
inline BedResult run_agitated_bed(const BedConfig& c, const BedRunControl& ctl) {
  validate_bed_config(c);
  const auto wall0 = std::chrono::steady_clock::now();
  BedResult res;
  BedSim sim(3);
  build_bed_scene(sim, c);
  std::optional<std::vector<double>> measurement_state = bed_to_stir(sim, c, ctl, res);
  if (!measurement_state) {
    res.interrupted = true;
    return res;
  }
  res.particles = sim.particles.size();
  for (std::size_t i = 0; i < sim.particles.size(); ++i) res.bed_mass_kg += 1 / sim.particles.inv_mass[i];
  res.dt_s = sim.dt();
  res.dt_over_tc = sim.dt() / sim.contact_time_report().contact_time_s;
  res.contact_time_pair = sim.contact_time_report().pair;
  check_with_time_step(c, sim);
  BedStirring stirring(c, ctl, sim, res, std::move(*measurement_state), wall0);
  stirring.stir();
  stirring.finish();
  return res;
}

}  // namespace mixstress
