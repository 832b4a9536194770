#pragma once
// Inputs of the agitated-bed scene: one table of parameters, each with its
// TOML key (section.key, unit in the name), command-line flag, unit, range and
// help, used for the scene file, the flags (which override the file), the
// --help text, validation and the provenance record. Defaults are the
// reference case of ../shared/spec/hare-bed.md.
#include <fmt/format.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "byte_digest.hpp"
#include "errors.hpp"
#include "hare_contacts.hpp"
#include "measurement.hpp"
#include "mixer_geometry.hpp"
#include "number_check.hpp"
#include "size_distribution.hpp"

namespace mixstress {

struct BedConfig {
  MixerGeometry geometry = MixerGeometry::reference();
  HareContacts contacts;
  SizeDistribution sizes;  // median 3 mm, span 0.18, +-3 sigma
  double bed_mass_kg = 0.25;
  double seed = 1;         // integer-valued (kept as double for the table)
  double ramp_s = 0;       // impeller speed ramp from 0 to rpm
  double dt_s = 7.5e-7;    // 0: use dt_over_tc
  double dt_over_tc = 0;   // > 0: dt = this x shortest contact time
  double force_dt = 0;     // 1: accept dt above the stability limit
  double revolutions = 1;  // measured after the steady state
  double max_spinup_revolutions = 8;
  double steady_tolerance = 0.05;  // half-revolution mean torques agreeing within this fraction
  double settle_ke_J = 1e-9;       // kinetic energy per particle that ends settling
  double settle_max_s = 0.6;
  double sample_interval_s = 1e-3;  // time series
  double snapshot_interval_rev = 0.25;
  double checkpoint_minutes = 30;
  double threads = 0;  // 0: all cores
  // The overlap guard, as fractions of the smallest radius: a contact deeper
  // than the first is a warning (with time and place), deeper than the
  // second an error that writes a checkpoint first.
  double overlap_warning = 0.05, overlap_error = 0.25;
  // The contact lists (host/contact_lists.hpp): the neighbour list's skin
  // as a fraction of the largest diameter (0: the engine's 0.1) and the
  // near list's shell as a fraction of the skin. The shell changes no
  // force (kernels/near_list.hpp); the skin changes the cell grid and so
  // the order of the sums, not the physics.
  double skin_over_d = 0, near_shell_fraction = 0.1;
  MeasurementConfig measurement;  // cells, sampling, attrition law
  std::string output = "agitated_bed.h5";
  std::string settled_dir = ".";  // where settled beds are kept for reuse
  std::string blade = "retreat";  // or "flat"
  // The particles' floating point (run.precision): "double", or "float"
  // (the engine's float instantiation: the trade study's row; time, angles
  // and every sum the host keeps stay double).
  std::string precision = "double";
  // What of the vessel is simulated (run.vessel): "whole", or "half" (the
  // half centred on the measurement sectors, periodic across half a turn:
  // host/half_turn.hpp; half the particles, the torque and the bed's sums
  // reported doubled).
  std::string vessel = "whole";
  bool half_vessel() const { return vessel == "half"; }
};

struct BedParam {
  std::string section, key;  // TOML [section] key
  std::string flag;          // command line, "" = file only
  std::string unit, help;
  double scale;   // stored value = given value x scale (e.g. mm -> m)
  double lo, hi;  // allowed range of the given value
  std::function<double&(BedConfig&)> ref;
  bool integer = false;    // a count, seed or index
  bool lo_open = false;    // lo itself is not allowed
  std::string model = "";  // the contact model it belongs to (contact.model), "" = every model
  NumberRule rule() const { return {lo, hi, integer, lo_open, unit}; }
  // How a message names it: "--rpm (impeller.rpm)" or "settle.max_time_s".
  std::string name() const { return flag.empty() ? section + "." + key : flag + " (" + section + "." + key + ")"; }
};

inline const std::vector<BedParam>& bed_params() {
  static const std::vector<BedParam> params = {
      {"bed", "mass_kg", "--bed-mass-kg", "kg", "bed mass", 1, 1e-4, 100, [](BedConfig& c) -> double& { return c.bed_mass_kg; }},
      {"bed", "median_diameter_mm", "--d-med-mm", "mm", "median particle diameter", 1e-3, 0.1, 20,
       [](BedConfig& c) -> double& { return c.sizes.median_diameter_m; }},
      {"bed", "span", "--span", "-",
       "(d90 - d10) / d50 of the size distribution (below 0.854 at 3 sigma: the smallest diameter stays positive)", 1, 0, 0.85,
       [](BedConfig& c) -> double& { return c.sizes.span; }},
      {"bed", "truncation_sigma", "", "-", "normal distribution truncated at +- this many sigma", 1, 0.5, 6,
       [](BedConfig& c) -> double& { return c.sizes.truncation_sigma; }},
      {"bed", "seed", "--seed", "-", "random seed of the fill", 1, 0, 4e9, [](BedConfig& c) -> double& { return c.seed; }, true},
      {"bed", "density_kg_m3", "", "kg/m^3", "solid density", 1, 10, 30000,
       [](BedConfig& c) -> double& { return c.contacts.density_kg_m3; }},
      {"impeller", "rpm", "--rpm", "rev/min", "impeller speed (anticlockwise from above)", 1, 0, 2000,
       [](BedConfig& c) -> double& { return c.geometry.rpm; }, false, true},
      {"impeller", "ramp_s", "--ramp-s", "s", "time to ramp the impeller from rest to full speed", 1, 0, 100,
       [](BedConfig& c) -> double& { return c.ramp_s; }},
      {"impeller", "tip_angle_deg", "", "deg", "retreat-curve blade angle to the radius at the tip", 1, 1, 79,
       [](BedConfig& c) -> double& { return c.geometry.tip_angle_deg; }},
      {"impeller", "hub_radius_mm", "", "mm", "hub radius", 1e-3, 0, 40, [](BedConfig& c) -> double& { return c.geometry.hub_radius_m; }},
      {"impeller", "root_radius_mm", "", "mm", "blade root radius", 1e-3, 0, 40,
       [](BedConfig& c) -> double& { return c.geometry.blade_root_radius_m; }},
      {"impeller", "tip_radius_mm", "", "mm", "blade tip radius", 1e-3, 1, 500,
       [](BedConfig& c) -> double& { return c.geometry.tip_radius_m; }},
      {"impeller", "blade_bottom_mm", "", "mm", "blade bottom (base clearance)", 1e-3, 0, 500,
       [](BedConfig& c) -> double& { return c.geometry.blade_bottom_m; }},
      {"impeller", "blade_top_mm", "", "mm", "blade top", 1e-3, 0.1, 500, [](BedConfig& c) -> double& { return c.geometry.blade_top_m; }},
      {"impeller", "blade_thickness_mm", "", "mm", "blade thickness", 1e-3, 0.1, 50,
       [](BedConfig& c) -> double& { return c.geometry.blade_thickness_m; }},
      {"impeller", "shaft_radius_mm", "", "mm", "shaft radius", 1e-3, 0.1, 100,
       [](BedConfig& c) -> double& { return c.geometry.shaft_radius_m; }},
      {"impeller", "shaft_bottom_mm", "", "mm", "shaft bottom height (the reference shaft starts on the hub)", 1e-3, 0, 500,
       [](BedConfig& c) -> double& { return c.geometry.shaft_bottom_m; }},
      {"vessel", "radius_mm", "", "mm", "vessel inner radius", 1e-3, 5, 2000,
       [](BedConfig& c) -> double& { return c.geometry.vessel_radius_m; }},
      {"contact", "kn_particle_N_m", "", "N/m", "particle-particle normal stiffness", 1, 1, 1e12,
       [](BedConfig& c) -> double& { return c.contacts.kn_pp; }, false, false, "linear"},
      {"contact", "kt_particle_N_m", "", "N/m", "particle-particle tangential stiffness", 1, 0, 1e12,
       [](BedConfig& c) -> double& { return c.contacts.kt_pp; }, false, false, "linear"},
      {"contact", "kn_impeller_N_m", "", "N/m", "particle-impeller normal stiffness", 1, 1, 1e12,
       [](BedConfig& c) -> double& { return c.contacts.kn_pi; }, false, false, "linear"},
      {"contact", "kt_impeller_N_m", "", "N/m", "particle-impeller tangential stiffness", 1, 0, 1e12,
       [](BedConfig& c) -> double& { return c.contacts.kt_pi; }, false, false, "linear"},
      {"contact", "kn_vessel_N_m", "", "N/m", "particle-vessel normal stiffness", 1, 1, 1e12,
       [](BedConfig& c) -> double& { return c.contacts.kn_pv; }, false, false, "linear"},
      {"contact", "kt_vessel_N_m", "", "N/m", "particle-vessel tangential stiffness", 1, 0, 1e12,
       [](BedConfig& c) -> double& { return c.contacts.kt_pv; }, false, false, "linear"},
      {"contact", "youngs_modulus_particle_Pa", "", "Pa", "particle Young's modulus (hertz-mindlin)", 1, 1e3, 1e13,
       [](BedConfig& c) -> double& { return c.contacts.particle.youngs_modulus_Pa; }, false, false, "hertz-mindlin"},
      {"contact", "poisson_ratio_particle", "", "-", "particle Poisson ratio (hertz-mindlin)", 1, 0, 0.5,
       [](BedConfig& c) -> double& { return c.contacts.particle.poisson_ratio; }, false, false, "hertz-mindlin"},
      {"contact", "youngs_modulus_impeller_Pa", "", "Pa", "impeller Young's modulus (hertz-mindlin)", 1, 1e3, 1e13,
       [](BedConfig& c) -> double& { return c.contacts.impeller.youngs_modulus_Pa; }, false, false, "hertz-mindlin"},
      {"contact", "poisson_ratio_impeller", "", "-", "impeller Poisson ratio (hertz-mindlin)", 1, 0, 0.5,
       [](BedConfig& c) -> double& { return c.contacts.impeller.poisson_ratio; }, false, false, "hertz-mindlin"},
      {"contact", "youngs_modulus_vessel_Pa", "", "Pa", "vessel Young's modulus (hertz-mindlin)", 1, 1e3, 1e13,
       [](BedConfig& c) -> double& { return c.contacts.vessel.youngs_modulus_Pa; }, false, false, "hertz-mindlin"},
      {"contact", "poisson_ratio_vessel", "", "-", "vessel Poisson ratio (hertz-mindlin)", 1, 0, 0.5,
       [](BedConfig& c) -> double& { return c.contacts.vessel.poisson_ratio; }, false, false, "hertz-mindlin"},
      {"contact", "impact_velocity_m_s", "", "m/s",
       "impact speed of the Hertz contact time that sets the time step (hertz-mindlin; the fastest expected impact)", 1, 1e-3, 1e3,
       [](BedConfig& c) -> double& { return c.contacts.impact_velocity_m_s; }, false, true, "hertz-mindlin"},
      {"contact", "restitution", "", "-", "coefficient of restitution (all pairs)", 1, 0.01, 1,
       [](BedConfig& c) -> double& { return c.contacts.restitution; }},
      {"contact", "sliding_friction", "", "-", "Coulomb friction coefficient (all pairs)", 1, 0, 10,
       [](BedConfig& c) -> double& { return c.contacts.sliding_friction; }},
      {"contact", "rolling_friction", "", "-", "rolling friction coefficient (all pairs)", 1, 0, 10,
       [](BedConfig& c) -> double& { return c.contacts.rolling_friction; }},
      {"time", "dt_s", "--dt", "s", "time step (0: use dt_over_tc)", 1, 0, 1e-2, [](BedConfig& c) -> double& { return c.dt_s; }},
      {"time", "dt_over_tc", "--dt-over-tc", "-", "time step as a fraction of the shortest contact time (used when dt = 0)", 1, 0, 1,
       [](BedConfig& c) -> double& { return c.dt_over_tc; }},
      {"time", "force_dt", "", "0/1", "accept a time step above the stability limit t_c/5", 1, 0, 1,
       [](BedConfig& c) -> double& { return c.force_dt; }, true},
      {"time", "revolutions", "--revolutions", "rev", "revolutions measured after the steady state", 1, 0, 1e4,
       [](BedConfig& c) -> double& { return c.revolutions; }, false, true},
      {"time", "max_spinup_revolutions", "", "rev", "give up waiting for the steady state after this many revolutions", 1, 0, 1e4,
       [](BedConfig& c) -> double& { return c.max_spinup_revolutions; }},
      {"time", "steady_tolerance", "", "-", "steady state: successive half-revolution mean torques agree within this fraction", 1, 1e-4, 1,
       [](BedConfig& c) -> double& { return c.steady_tolerance; }},
      {"lists", "skin_over_d", "--skin-over-d", "-",
       "neighbour-list skin as a fraction of the largest diameter (0: 0.1); larger rebuilds less often and checks more pairs", 1, 0, 2,
       [](BedConfig& c) -> double& { return c.skin_over_d; }},
      {"lists", "near_shell_fraction", "--near-shell", "-",
       "near-list shell as a fraction of the skin: the pairs the pair pass tests between near-list builds (speed only: no force depends on it)",
       1, 0, 1, [](BedConfig& c) -> double& { return c.near_shell_fraction; }, false, true},
      {"settle", "ke_per_particle_J", "", "J", "settling ends below this kinetic energy per particle", 1, 0, 1,
       [](BedConfig& c) -> double& { return c.settle_ke_J; }},
      {"settle", "max_time_s", "", "s", "longest settling", 1, 0.01, 100, [](BedConfig& c) -> double& { return c.settle_max_s; }},
      {"output", "sample_interval_s", "", "s", "time-series interval", 1, 1e-6, 10,
       [](BedConfig& c) -> double& { return c.sample_interval_s; }},
      {"output", "snapshot_interval_rev", "--snapshot-interval-rev", "rev", "particle snapshot interval (0: none)", 1, 0, 1e4,
       [](BedConfig& c) -> double& { return c.snapshot_interval_rev; }},
      {"output", "checkpoint_minutes", "--checkpoint-minutes", "min", "wall time between checkpoints", 1, 0.01, 1e5,
       [](BedConfig& c) -> double& { return c.checkpoint_minutes; }},
      {"measurement", "centre_deg", "--sector-centre-deg", "deg", "lab-frame angle of the measurement sectors' centre line", 1, -360, 360,
       [](BedConfig& c) -> double& { return c.measurement.centre_deg; }},
      {"measurement", "height_mm", "--cell-height-mm", "mm", "height of the cell grids (0: the settled bed height)", 1e-3, 0, 5000,
       [](BedConfig& c) -> double& { return c.measurement.height_m; }},
      {"measurement", "interval_deg", "--interval-deg", "deg", "measurement interval of impeller rotation (must divide 360)", 1, 0.1, 180,
       [](BedConfig& c) -> double& { return c.measurement.interval_deg; }},
      {"measurement", "sample_steps", "--sample-steps", "steps", "a sampling instant every this many time steps", 1, 1, 1e7,
       [](BedConfig& c) -> double& { return c.measurement.sample_steps; }, true},
      {"measurement", "report_cell", "--report-cell", "-", "cell (1-based) whose tau_D against impeller angle is printed", 1, 1, 400,
       [](BedConfig& c) -> double& { return c.measurement.report_cell; }, true},
      {"attrition", "tau_ref_MPa", "--tau-ref-mpa", "MPa", "reference shear stress of the shear-cell law", 1e6, 1e-9, 1e6,
       [](BedConfig& c) -> double& { return c.measurement.law.tau_ref_Pa; }},
      {"attrition", "K_N", "--attrition-kn", "%", "K_N of the shear-cell law (W in percent by mass)", 1, 0, 1e6,
       [](BedConfig& c) -> double& { return c.measurement.law.K_N; }},
      {"attrition", "phi", "--attrition-phi", "-", "strain exponent phi of the shear-cell law", 1, 0, 10,
       [](BedConfig& c) -> double& { return c.measurement.law.phi; }},
      {"attrition", "beta", "--attrition-beta", "-", "exponent beta of the shear-cell law", 1, 0, 10,
       [](BedConfig& c) -> double& { return c.measurement.law.beta; }},
      {"guard", "overlap_warning", "--overlap-warning", "-",
       "warn when a contact's overlap exceeds this fraction of the smallest radius (time and place named)", 1, 1e-4, 1,
       [](BedConfig& c) -> double& { return c.overlap_warning; }},
      {"guard", "overlap_error", "--overlap-error", "-",
       "stop with an error (a checkpoint written first) when a contact's overlap exceeds this fraction of the smallest radius", 1, 1e-4, 2,
       [](BedConfig& c) -> double& { return c.overlap_error; }},
      {"run", "threads", "--threads", "-", "OpenMP threads (0: all cores)", 1, 0, 256, [](BedConfig& c) -> double& { return c.threads; },
       true},
  };
  return params;
}

// Checks a given (unscaled) value against its parameter's range.
inline void check_range(const BedParam& p, double v, const std::string& where) {
  if (const std::string why = p.rule().violation(v); !why.empty())
    throw InputError(fmt::format("{}: {}.{} = {}", where, p.section, p.key, why));
}

// Does the parameter apply to the scene's contact model?
inline bool applies(const BedParam& p, const BedConfig& c) { return p.model.empty() || p.model == c.contacts.model; }

// The contact model in a key: nothing for the linear one (so its keys, and
// the settled beds and runs cached under them, stay those of before the
// choice existed), else " contact.model=<name>".
inline std::string model_key(const BedConfig& c) {
  return (c.contacts.model == "linear" ? "" : " contact.model=" + c.contacts.model) +
         (c.contacts.tangential == "history" ? "" : " contact.tangential=" + c.contacts.tangential);
}

// The simulated part of the vessel in a key: nothing for the whole one
// (the keys of before the choice), else " run.vessel=half" (in the settled
// bed's, the run's and the steady state's: a half bed is another bed).
inline std::string vessel_key(const BedConfig& c) { return c.half_vessel() ? " run.vessel=" + c.vessel : ""; }

// The settled bed depends on these inputs only (not on rpm, time step of the
// measurement, output...): a changed value means a new settled bed.
inline std::string settled_bed_key(BedConfig c) {
  std::string key = "agitated-bed settled v1" + model_key(c) + vessel_key(c);
  for (const auto& p : bed_params()) {
    if (!applies(p, c)) continue;
    if (p.section == "bed" || p.section == "contact" || p.section == "vessel" || p.section == "impeller" || p.key == "dt_s" ||
        p.key == "dt_over_tc" || p.key == "skin_over_d" || p.section == "settle")
      if (p.key != "rpm" && p.key != "ramp_s") key += fmt::format(" {}.{}={}", p.section, p.key, p.ref(c));
  }
  key += " blade=" + c.blade;
  return key;
}

}  // namespace mixstress
