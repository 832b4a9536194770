#pragma once
// The agitated-bed run: fill (or reuse a settled bed), spin up until the
// impeller torque is in a cyclic steady state, then measure a number of
// revolutions, sampling time series and particle snapshots. Checkpoints carry
// the simulation and this run's own state, so a resumed run ends bitwise like
// an uninterrupted one. The parts: bed_run_types.hpp (what a run keeps),
// bed_checks.hpp, settled_bed.hpp, bed_run_state.hpp, bed_stirring.hpp.
#include <chrono>
#include <optional>
#include <vector>

#include "bed_checks.hpp"
#include "bed_config.hpp"
#include "bed_run_state.hpp"
#include "bed_run_types.hpp"
#include "bed_stirring.hpp"
#include "hare_materials.hpp"
#include "settled_bed.hpp"
#include "snapshot_file.hpp"
#include "state_file.hpp"

namespace mixstress {

// The bed to stir: the settled bed (filled and settled, or reused) at t = 0,
// or the state of a checkpoint. Returns the measurement sums to restore (a
// checkpoint's), or nullopt if settling was interrupted.
template <class Model, class T>
std::optional<std::vector<double>> bed_to_stir(Simulation<T, Model>& sim, const BedConfig& c, const BedRunControl<Model, T>& ctl,
                                               BedResult& res) {
  BedRunState& st = res.run;
  std::vector<double> measurement_state;
  if (!ctl.resume_path.empty()) {
    // A study's common steady state may be of the other precision (a float
    // variant of a double reference): read converted. A run's own
    // checkpoint is of its own (the run key names the precision).
    const bool from_steady_state = !ctl.resume_key.empty();
    load_state(
        sim, ctl.resume_path, from_steady_state ? ctl.resume_key : run_key(c),
        [&](const h5::File& f) {
          detail::read_run_state(f, st);
          read_snapshots(f, "run/snapshots", res.snapshots);
          st.earlier_wall_s = f.has("run/wall_s") ? f.read_scalar<double>("run/wall_s") : 0.0;
          if (from_steady_state) return;  // the variant's measurement begins empty, by its own settings
          measurement_state.resize(f.rows("run/measurement_state"));
          f.read("run/measurement_state", measurement_state.data(), measurement_state.size());
        },
        from_steady_state);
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
  st.settle_time_s = res.settled.settle_time_s;
  st.settled_bed_reused = res.settled.reused;
  return measurement_state;
}

// A Hertz contact is the shorter the faster the impact (t_c ~ v^(-1/5)),
// and the blade tip strikes at its own speed: when the tip is faster than
// the speed the contact time was estimated at, the step's fraction of a tip
// impact's contact time is larger by (v_tip / v0)^(1/5). Past the limit
// refused (unless forced); below it said, as a warning.
template <class Model, class T>
std::optional<std::string> check_tip_impact(const BedConfig& c, const Simulation<T, Model>& sim) {
  if constexpr (!is_hertz_model<Model>) {
    return std::nullopt;
  } else {
    const double v0 = c.contacts.impact_velocity_m_s, v_tip = c.geometry.rpm * 2 * M_PI / 60 * c.geometry.tip_radius_m;
    if (!(v_tip > v0)) return std::nullopt;
    const double tc_s = sim.contact_time_report().contact_time_s * std::pow(v0 / v_tip, 0.2);
    const double fraction = sim.dt() / tc_s, limit = sim.settings().max_dt_fraction;
    const std::string what = fmt::format(
        "the blade tip moves at {:.3g} m/s (impeller.rpm = {:g}), faster than contact.impact_velocity_m_s = {:g} m/s: a tip "
        "impact's Hertz contact time is {:.3g} s, and dt = {:.3g} s is {:.3f} of it",
        v_tip, c.geometry.rpm, v0, tc_s, sim.dt(), fraction);
    if (fraction > limit && c.force_dt == 0)
      throw InputError(
          fmt::format("{}, above the stability limit {:g}: set contact.impact_velocity_m_s to the tip speed (a "
                      "shorter step) or force it",
                      what, limit));
    return what;
  }
}

// Checks that need the time step, known only once the bed is ready.
template <class Model, class T>
void check_with_time_step(const BedConfig& c, const Simulation<T, Model>& sim) {
  check_run_length(c, sim.dt());  // (for time.dt_over_tc)
  // Every measurement interval must hold sampling instants.
  const double steps_per_interval = c.measurement.interval_deg / 360 * 60 / c.geometry.rpm / sim.dt();
  if (c.measurement.sample_steps > steps_per_interval)
    throw InputError(
        fmt::format("measurement.sample_steps = {:g} steps is more than the {:.0f} steps of one measurement interval "
                    "({:g} deg at {:g} rpm, dt = {:.3g} s): the intervals would hold no sampling instant",
                    c.measurement.sample_steps, steps_per_interval, c.measurement.interval_deg, c.geometry.rpm, sim.dt()));
}

// The whole run: the bed, the stirring, the results.
template <class Model = BedModel, class T = double>
BedResult run_agitated_bed(const BedConfig& c, const BedRunControl<Model, T>& ctl) {
  validate_bed_config(c);
  const auto wall0 = std::chrono::steady_clock::now();
  BedResult res;
  Simulation<T, Model> sim(3);
  build_bed_scene(sim, c);
  std::optional<std::vector<double>> measurement_state = bed_to_stir(sim, c, ctl, res);
  if (!measurement_state) {
    res.interrupted = true;
    return res;
  }
  res.particles = sim.particles.size();
  for (std::size_t i = 0; i < sim.particles.size(); ++i) res.bed_mass_kg += 1 / sim.particles.inv_mass[i];
  if (sim.half_turn_periodic()) res.bed_mass_kg *= 2;  // the whole vessel's (the half simulated)
  res.dt_s = sim.dt();
  res.dt_over_tc = sim.dt() / sim.contact_time_report().contact_time_s;
  res.contact_time_pair = sim.contact_time_report().pair;
  check_with_time_step(c, sim);
  if (const auto w = check_tip_impact(c, sim)) {
    res.warnings.push_back(*w);
    if (ctl.warn) ctl.warn(*w);
  }
  BedStirring<Model, T> stirring(c, ctl, sim, res, std::move(*measurement_state), wall0);
  stirring.stir();
  stirring.finish();
  return res;
}

}  // namespace mixstress
