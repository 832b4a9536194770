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
#include <string>
#include <type_traits>
#include <vector>

#include "bed_config.hpp"
#include "bed_fill.hpp"
#include "hare_materials.hpp"
#include "measurement.hpp"
#include "mixer_geometry.hpp"
#include "simulation.hpp"
#include "state_file.hpp"

namespace mixstress {

// The default contact model (contact.model = "linear"); the run is a
// template on the model (HertzMindlinRolling: "hertz-mindlin").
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

struct Snapshot {
  double time_s, revolution;
  double impeller_angle_rad;  // lab-frame angle of blade 1's tip (body +x axis)
  std::vector<Vec3<double>> position, velocity, angular_velocity;
  std::vector<double> radius;
  std::vector<std::int32_t> id;
  std::vector<Mat3<double>> contact_stress;  // N m, sum_c f (x) l per particle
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

template <class Model = BedModel>
struct BedRunControl {
  std::string resume_path;                 // continue from this checkpoint
  std::string checkpoint_path;             // where checkpoints go
  std::int64_t checkpoint_every_steps = 0; // > 0: also checkpoint on this step schedule (tests)
  std::int64_t stop_at_step = -1;          // >= 0: checkpoint and stop at this step (tests of the restart)
  const std::atomic<int>* stop = nullptr;  // set by a signal: checkpoint and return
  std::function<void(const Simulation<double, Model>&, const BedRunState&, double steps_per_s)> progress;  // called about once a second
  std::function<void(const Simulation<double, Model>&, double ke_per_particle_J)> settle_progress;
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

// The particles the fill will draw, from the mean particle mass (E[d^3] of
// the normal distribution).
inline double expected_particle_count(const BedConfig& c) {
  const double dm = c.sizes.median_diameter_m, sig = c.sizes.sigma_m();
  const double mean_mass = c.contacts.density_kg_m3 * M_PI / 6 * dm * (dm * dm + 3 * sig * sig);
  return c.bed_mass_kg / mean_mass;
}

// Room for the loose lattice the fill starts from.
inline double bed_domain_top(const BedConfig& c) {
  return lattice_domain_top(c.geometry, c.sizes.d_max(), expected_particle_count(c) + 1);
}

// Beyond this, memory and time: refused before filling.
inline constexpr double kMaxBedParticles = 5e6;
// A run longer than this many steps is refused (about a week at a few
// thousand steps a second): an input mistake, not a run anyone waits for.
inline constexpr double kMaxRunSteps = 1e9;

// Solid fractions a settled bed of spheres can have, as measure_bed counts
// it (the impeller's volume is not taken from the annulus, so a little low).
inline constexpr double kSolidFractionMin = 0.2, kSolidFractionMax = 0.75;

inline MixerGeometry bed_geometry(const BedConfig& c) {
  MixerGeometry g = c.geometry;
  g.blade = c.blade == "flat" ? BladeShape::flat : BladeShape::retreat_curve;
  g.shaft_top_m = bed_domain_top(c);
  return g;
}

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

template <class Model>
void build_bed_scene(Simulation<double, Model>& sim, const BedConfig& c) {
  set_hare_contacts(sim, c.contacts);
  sim.settings.dt_s = c.dt_s;
  if (c.dt_s <= 0) {
    if (c.dt_over_tc <= 0) throw InputError("time.dt_s = 0 needs time.dt_over_tc > 0");
    sim.settings.dt_fraction_of_contact_time = c.dt_over_tc;
  }
  sim.settings.force_dt = c.force_dt != 0;
  const MixerGeometry g = bed_geometry(c);
  const double d = c.sizes.d_max();
  sim.set_domain({-g.vessel_radius_m - d, -g.vessel_radius_m - d, -d}, {g.vessel_radius_m + d, g.vessel_radius_m + d, g.shaft_top_m});
  add_mixer(sim, g, kVessel, kImpeller);
}

// Bed height: the solid fraction is measured in horizontal slices one median
// diameter thick (particle volume by centre, annulus between impeller core and
// vessel); the bulk value is the mean over the slices from 2 d to half of the
// highest centre; the height is where the slice value falls to half the bulk,
// interpolated. The solid fraction is the solid volume over the annulus
// volume up to that height.
template <class Model>
void measure_bed(const Simulation<double, Model>& sim, const BedConfig& c, SettledBed& out) {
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
template <class Model>
std::string settled_bed_problem(const Simulation<double, Model>& sim, const BedConfig& c, const SettledBed& b) {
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
template <class Model>
SettledBed settled_bed(Simulation<double, Model>& sim, const BedConfig& c,
                       const std::type_identity_t<std::function<void(const Simulation<double, Model>&, double)>>& progress = nullptr,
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
    sim = Simulation<double, Model>(3);
    build_bed_scene(sim, c);
  }
  {
    if (state_key(out.partial_file) == partial_key) {
      load_state(sim, out.partial_file, partial_key);
      out.continued = true;
    } else {
      const auto diameters = draw_diameters(c.sizes, c.contacts.density_kg_m3, c.bed_mass_kg, 0, std::uint64_t(c.seed));
      place_on_lattice(sim, bed_geometry(c), diameters, c.contacts.density_kg_m3, kParticle, std::uint64_t(c.seed));
      sim.prepare();  // (a loaded state is ready as saved: preparing again would change the rebuild schedule)
    }
    const SettleReport st = settle<double, Model>(sim, c.settle_ke_J, c.settle_max_s, 2000, progress, 0.0, stop);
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
  std::string key = "agitated-bed run v1" + model_key(c);
  BedConfig copy = c;
  for (const auto& p : bed_params())
    if (applies(p, c) && p.key != "threads" && p.key != "checkpoint_minutes" && p.section != "guard")
      key += fmt::format(" {}.{}={}", p.section, p.key, p.ref(copy));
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
// Snapshots under `prefix` (the run file's /snapshots, or a checkpoint's).
inline void write_snapshots(h5::File& f, const std::string& prefix, const std::vector<Snapshot>& snaps) {
  f.group(prefix);
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    const Snapshot& s = snaps[k];
    const std::string g = fmt::format("{}/{:05d}", prefix, k);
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
inline void read_snapshots(const h5::File& f, const std::string& prefix, std::vector<Snapshot>& snaps) {
  snaps.clear();
  for (std::size_t k = 0;; ++k) {
    const std::string g = fmt::format("{}/{:05d}", prefix, k);
    if (!f.has(prefix) || !f.has(g)) break;
    Snapshot s;
    s.time_s = f.read_scalar<double>(g + "/time_s");
    s.revolution = f.read_scalar<double>(g + "/revolution");
    s.impeller_angle_rad = f.read_scalar<double>(g + "/impeller_angle_rad");
    const std::size_t n = f.rows(g + "/radius_m");
    s.position.resize(n); s.velocity.resize(n); s.angular_velocity.resize(n); s.radius.resize(n); s.id.resize(n);
    s.contact_stress.resize(n);
    f.read(g + "/position_m", reinterpret_cast<double*>(s.position.data()), n, 3);
    f.read(g + "/velocity_m_s", reinterpret_cast<double*>(s.velocity.data()), n, 3);
    f.read(g + "/angular_velocity_rad_s", reinterpret_cast<double*>(s.angular_velocity.data()), n, 3);
    f.read(g + "/radius_m", s.radius.data(), n);
    f.read(g + "/id", s.id.data(), n);
    f.read(g + "/contact_stress_Nm", reinterpret_cast<double*>(s.contact_stress.data()), n, 9);
    snaps.push_back(std::move(s));
  }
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

template <class Model = BedModel>
BedResult run_agitated_bed(const BedConfig& c, const BedRunControl<Model>& ctl) {
  validate_bed_config(c);
  const auto wall0 = std::chrono::steady_clock::now();
  BedResult res;
  auto warn = [&](const std::string& w) {
    res.warnings.push_back(w);
    if (ctl.warn) ctl.warn(w);
  };
  Simulation<double, Model> sim(3);
  build_bed_scene(sim, c);
  const std::string key = run_key(c);
  BedRunState& st = res.run;
  std::vector<double> measurement_state;
  std::vector<Snapshot>& snaps = res.snapshots;
  const double omega = c.geometry.omega_rad_s();
  if (!ctl.resume_path.empty()) {
    load_state(sim, ctl.resume_path, key, [&](const h5::File& f) {
      detail::read_run_state(f, st);
      detail::read_snapshots(f, "run/snapshots", snaps);
      st.earlier_wall_s = f.has("run/wall_s") ? f.read_scalar<double>("run/wall_s") : 0.0;
      measurement_state.resize(f.rows("run/measurement_state"));
      f.read("run/measurement_state", measurement_state.data(), measurement_state.size());
    });
    res.settled.reused = true;
    res.settled.height_m = st.settled_height_m;
    res.settled.solid_fraction = st.settled_solid_fraction;
  } else {
    res.settled = settled_bed(sim, c, ctl.settle_progress, [&] { return ctl.stop && ctl.stop->load() != 0; });
    for (const auto& w : res.settled.warnings) warn(w);
    if (res.settled.interrupted) {
      res.interrupted = true;
      return res;
    }
    sim.time_s = 0;
    sim.step_count = 0;
    st.start_time_s = sim.time_s;
    st.start_angle_rad = sim.bodies[0].angle_rad;
    st.settled_height_m = res.settled.height_m;
    st.settled_solid_fraction = res.settled.solid_fraction;
  }
  if (ctl.resume_path.empty()) sim.largest_overlap_m = 0;  // the stirred run's, not the settling's
  const double cell_height_m = c.measurement.height_m > 0 ? c.measurement.height_m : st.settled_height_m;
  res.measurement = MeasurementRecorder(measurement_systems(c.measurement, c.geometry.vessel_radius_m, cell_height_m), c.measurement.interval_deg);
  if (!measurement_state.empty()) res.measurement.restore(measurement_state);
  MeasurementRecorder& rec = res.measurement;
  const auto sample_steps = static_cast<std::int64_t>(c.measurement.sample_steps);
  res.particles = sim.particles.size();
  for (std::size_t i = 0; i < sim.particles.size(); ++i) res.bed_mass_kg += 1 / sim.particles.inv_mass[i];
  res.dt_s = sim.dt();
  res.dt_over_tc = sim.dt() / sim.contact_time_report().contact_time_s;
  res.contact_time_pair = sim.contact_time_report().pair;
  check_run_length(c, sim.dt());  // (for time.dt_over_tc: the time step is known only now)
  // Every measurement interval must hold sampling instants.
  const double steps_per_interval = c.measurement.interval_deg / 360 * 60 / c.geometry.rpm / sim.dt();
  if (c.measurement.sample_steps > steps_per_interval)
    throw InputError(fmt::format("measurement.sample_steps = {:g} steps is more than the {:.0f} steps of one measurement interval "
                                 "({:g} deg at {:g} rpm, dt = {:.3g} s): the intervals would hold no sampling instant",
                                 c.measurement.sample_steps, steps_per_interval, c.measurement.interval_deg, c.geometry.rpm, sim.dt()));
  auto revolution = [&] { return (sim.bodies[0].angle_rad - st.start_angle_rad) / (2 * M_PI); };
  auto checkpoint = [&] {
    if (ctl.checkpoint_path.empty()) return;
    save_state(sim, ctl.checkpoint_path, key, [&](h5::File& f) {
      detail::write_run_state(f, st);
      detail::write_snapshots(f, "run/snapshots", snaps);
      f.write("run/measurement_state", rec.state());
      f.write_scalar<double>("run/wall_s", st.earlier_wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
    });
  };
  // The overlap guard: a contact deeper than the warning level is named once
  // (time and place); one deeper than the error level stops the run after a
  // checkpoint.
  const double smallest_radius_m = sim.smallest_radius_m();
  bool overlap_warned = false, overlap_stop_due = false;
  auto guard_overlap = [&] {
    const double rel = sim.largest_overlap_m / smallest_radius_m;
    if (rel <= c.overlap_warning || (overlap_warned && rel <= c.overlap_error)) return;
    const auto d = sim.deepest_contact();
    const std::string where = fmt::format(
        "an overlap of {:.3g} of the smallest radius ({:.3g} mm) at t = {:.5g} s, revolution {:.3f}; deepest now: particle {} at "
        "(r, theta, z) = ({:.1f} mm, {:.0f} deg, {:.1f} mm) against {}, {:.3g} of its radius",
        rel, sim.largest_overlap_m * 1e3, sim.time_s, revolution(), d.id, std::hypot(d.position_m.x, d.position_m.y) * 1e3,
        std::atan2(d.position_m.y, d.position_m.x) * 180 / M_PI, d.position_m.z * 1e3, d.partner, d.relative);
    if (rel > c.overlap_error) {
      if (sim.drift_ahead()) {
        overlap_stop_due = true;  // the checkpoint needs a whole step: after the next one, which is not fused
        return;
      }
      std::string saved;
      if (!ctl.checkpoint_path.empty()) {
        checkpoint();
        saved = "; checkpoint written to " + ctl.checkpoint_path;
      }
      throw RunError(fmt::format("{}, beyond guard.overlap_error = {:g}: the contacts are too soft or the time step too long for this "
                                 "scene, or particles are wedged (see the clearance warnings){}",
                                 where, c.overlap_error, saved));
    }
    warn(fmt::format("{}, beyond guard.overlap_warning = {:g}: check the stiffness, the time step and the clearances", where,
                     c.overlap_warning));
    overlap_warned = true;
  };
  auto begin_measuring = [&](double rev) {
    st.phase = BedPhase::measure;
    st.measure_start_rev = rev;
    st.next_snapshot_rev = rev;
    rec.start(sim.bodies[0].angle_rad);
  };
  auto last_checkpoint = std::chrono::steady_clock::now(), last_progress = last_checkpoint;
  std::int64_t steps_at_progress = sim.step_count;
  bool checkpoint_waiting = false;  // a timed checkpoint fell due half a step ahead (step(true)): after the next step
  int checkpoints_failed = 0;       // periodic checkpoints in a row that could not be written
  while (st.phase != BedPhase::done) {
    const bool stop = (ctl.stop && ctl.stop->load()) || sim.step_count == ctl.stop_at_step;
    if (stop && !sim.drift_ahead()) {
      checkpoint();
      res.interrupted = true;
      break;
    }
    const double t_run = sim.time_s - st.start_time_s;
    sim.bodies[0].omega_rad_s = c.ramp_s > 0 ? omega * std::min(1.0, t_run / c.ramp_s) : omega;
    // Contact stresses are summed only on the steps that end in a snapshot.
    const double rev_after = revolution() + sim.bodies[0].omega_rad_s * sim.dt() / (2 * M_PI);
    const bool snapshot_now = st.phase == BedPhase::measure && c.snapshot_interval_rev > 0 && rev_after >= st.next_snapshot_rev;
    const bool measuring = st.phase == BedPhase::measure;
    const bool sample_now = measuring && sim.step_count % sample_steps == 0;
    sim.record_stress = snapshot_now || sample_now;
    // The next step's drift is fused into this one's finish pass unless
    // something after it may read the particles: a stop, a checkpoint, a
    // series sample (kinetic energy), the end; snapshots and samples record
    // stresses, which step() never fuses. Predicted with a step's margin:
    // an unfused step costs a pass, not a result.
    const double dt = sim.dt(), rev_step = std::abs(sim.bodies[0].omega_rad_s) * dt / (2 * M_PI);
    const bool next_follows = !stop && !checkpoint_waiting && !overlap_stop_due && sim.step_count + 1 != ctl.stop_at_step &&
                              !(ctl.checkpoint_every_steps > 0 && (sim.step_count + 1) % ctl.checkpoint_every_steps == 0) &&
                              sim.time_s + 2 * dt < st.next_sample_s &&
                              c.revolutions > 2 * rev_step &&  // (else the step that starts measuring may end the run)
                              !(st.phase == BedPhase::measure && rev_after + 2 * rev_step >= st.measure_start_rev + c.revolutions);
    const auto step0 = std::chrono::steady_clock::now();
    try {
      sim.step(next_follows);
    } catch (const RunError& e) {
      // A particle left the vessel (or its history overflowed): stop, and
      // let the caller write what was computed so far.
      res.stopped_by = e.what();
      break;
    }
    if (sample_now)
      rec.sample(sim.bodies[0].angle_rad, std::int64_t(sim.particles.size()), sim.particles.position.data(), sim.particles.velocity.data(),
                 sim.particles.inv_mass.data(), sim.contact_stress.data());
    if (measuring) {
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - step0).count();
      (sample_now ? res.sampled_step_s : res.plain_step_s) += secs;
      ++(sample_now ? res.sampled_steps : res.plain_steps);
    }
    const double tz = sim.body_load(0).torque.z;
    const double rev = revolution();
    if (sim.largest_overlap_m > c.overlap_warning * smallest_radius_m) guard_overlap();
    // Half-revolution means of the torque decide the steady state.
    st.torque_sum += tz;
    st.torque_steps += 1;
    if (rev >= 0.5 * double(st.half_rev_torque.size() + 1)) {
      st.half_rev_torque.push_back(st.torque_sum / st.torque_steps);
      st.torque_sum = st.torque_steps = 0;
      const std::size_t k = st.half_rev_torque.size();
      // The first half revolution is the start-up transient: compare from the
      // second and third on.
      const bool agree = k >= 3 && std::abs(st.half_rev_torque[k - 1] - st.half_rev_torque[k - 2]) <=
                                       c.steady_tolerance * std::max(std::abs(st.half_rev_torque[k - 1]), std::abs(st.half_rev_torque[k - 2]));
      if (st.phase == BedPhase::spin_up) {
        if (agree) {
          st.steady_revolution = rev;
          begin_measuring(rev);
        }
      }
    }
    if (sim.time_s >= st.next_sample_s) {
      st.series.time_s.push_back(sim.time_s);
      st.series.revolution.push_back(rev);
      st.series.torque_z_Nm.push_back(tz);
      st.series.power_W.push_back(-tz * sim.bodies[0].omega_rad_s);
      st.series.kinetic_energy_J.push_back(sim.kinetic_energy());
      st.series.contacts.push_back(double(sim.pair_contacts + sim.wall_contacts()));
      st.series.particles_lost.push_back(0);
      st.series.phase.push_back(double(static_cast<int>(st.phase)));
      st.next_sample_s += c.sample_interval_s;
    }
    if (st.phase == BedPhase::spin_up && rev >= c.max_spinup_revolutions) {
      st.steady_revolution = -rev;  // negative: the steady state was not reached
      begin_measuring(rev);
    }
    if (st.phase == BedPhase::measure) {
      if (snapshot_now) {
        snaps.push_back({sim.time_s, rev, sim.bodies[0].angle_rad, sim.particles.position, sim.particles.velocity, sim.particles.angular_velocity,
                         sim.particles.radius, sim.particles.id, sim.contact_stress});
        st.next_snapshot_rev += c.snapshot_interval_rev;
      }
      if (rev >= st.measure_start_rev + c.revolutions) st.phase = BedPhase::done;
    }
    const auto now = std::chrono::steady_clock::now();
    if (checkpoint_waiting || (ctl.checkpoint_every_steps > 0 && sim.step_count % ctl.checkpoint_every_steps == 0) ||
        std::chrono::duration<double>(now - last_checkpoint).count() > 60 * c.checkpoint_minutes) {
      checkpoint_waiting = sim.drift_ahead();
      if (!checkpoint_waiting) {
        // A periodic checkpoint that cannot be written (a full disk) must not
        // kill a run whose results may still fit: a warning, and on.
        // Named once; then tried on schedule, and its return is named too.
        try {
          checkpoint();
          if (checkpoints_failed > 0)
            warn(fmt::format("the periodic checkpoint is written again, after {} that could not be", checkpoints_failed));
          checkpoints_failed = 0;
        } catch (const std::exception& e) {
          if (checkpoints_failed++ == 0)
            warn(fmt::format("the periodic checkpoint could not be written ({}); the run goes on, trying again every {:g} min",
                             e.what(), c.checkpoint_minutes));
        }
        last_checkpoint = now;
      }
    }
    if (ctl.progress && std::chrono::duration<double>(now - last_progress).count() >= 1.0) {
      const double rate = double(sim.step_count - steps_at_progress) / std::chrono::duration<double>(now - last_progress).count();
      ctl.progress(sim, st, rate);
      last_progress = now;
      steps_at_progress = sim.step_count;
    }
  }
  // Mean torque over the measured revolutions (from the series).
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < st.series.time_s.size(); ++k)
    if (st.series.phase[k] == double(static_cast<int>(BedPhase::measure))) { sum += st.series.torque_z_Nm[k]; ++n; }
  res.mean_torque_measured_Nm = n > 0 ? sum / n : 0;
  res.largest_overlap_m = sim.largest_overlap_m;
  res.smallest_radius_m = sim.smallest_radius_m();
  if (rec.sample_count() > 0)  // (none when a physics error stopped the run before measuring)
    for (int s = 0; s < int(rec.systems().size()); ++s) {
      res.systems.push_back(analyse(rec, s, omega, c.measurement.law));
      const auto& cells = res.systems.back().cell_particles_mean;
      if (std::all_of(cells.begin(), cells.end(), [](double particles) { return particles == 0; }))
        warn(fmt::format("measurement system {} ({:g} deg, {} divisions) held no particle in any cell: its W is 0 (cells {:.3g} mm "
                         "high; measurement.height_mm)",
                         s, res.systems.back().system.sector_deg, res.systems.back().system.divisions,
                         res.systems.back().system.height_m * 1e3));
    }
  // Wall time of the whole run, across resumes.
  res.wall_s = st.earlier_wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (res.stopped_by.empty()) sim.require_step_end();  // the last step was never fused (next_follows above)
  res.final_position = sim.particles.position;
  res.final_velocity = sim.particles.velocity;
  res.final_id = sim.particles.id;
  if (ctl.write_result && !res.interrupted) {
    try {
      ctl.write_result(res);
    } catch (const std::exception& e) {
      // Keep what was computed: the end state as a checkpoint, from which
      // --resume writes the results without simulating again.
      std::string kept = "nothing could be saved";
      if (!ctl.checkpoint_path.empty() && res.stopped_by.empty()) {
        try {
          checkpoint();
          kept = fmt::format("the finished run is saved in {}: make room, then --resume {} writes the results without simulating again",
                             ctl.checkpoint_path, ctl.checkpoint_path);
        } catch (const std::exception& e2) {
          kept = std::filesystem::exists(ctl.checkpoint_path)
                     ? fmt::format("the end state could not be saved either ({}); the last checkpoint {} is kept: make room, then "
                                   "--resume {} continues from it",
                                   e2.what(), ctl.checkpoint_path, ctl.checkpoint_path)
                     : fmt::format("the end state could not be saved either ({})", e2.what());
        }
      }
      throw IoError(fmt::format("{}; {}", e.what(), kept));
    }
  }
  return res;
}

}  // namespace mixstress
