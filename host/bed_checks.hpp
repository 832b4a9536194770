#pragma once
// The agitated bed's checks that need more than one input (before any
// work), and the warnings about a scene a user should see before the run.
#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "bed_config.hpp"
#include "bed_geometry.hpp"
#include "errors.hpp"
#include "measurement.hpp"
#include "mixer_geometry.hpp"

namespace mixstress {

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
    throw InputError(
        fmt::format("the run could take {:.3g} steps ({:.3g} s of settling, ramp, spin-up and measurement at dt = {:.3g} s), "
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
    throw InputError(
        fmt::format("bed.mass_kg = {:g} kg of {:g} mm particles: the loose fill reaches {:.3g} m, and a fall from there "
                    "takes {:.2g} s, too long for settle.max_time_s = {:g} s: a smaller bed, or a longer settling",
                    c.bed_mass_kg, c.sizes.median_diameter_m * 1e3, top_m, fall_s, c.settle_max_s));
  const double particles = expected_particle_count(c);
  if (particles > kMaxBedParticles)
    throw InputError(
        fmt::format("bed.mass_kg = {:g} kg of {:g} mm particles makes about {:.3g} particles, more than the {:g} this "
                    "program takes: larger particles or a smaller bed",
                    c.bed_mass_kg, c.sizes.median_diameter_m * 1e3, particles, kMaxBedParticles));
  if (c.geometry.blade_top_m >= top_m)
    throw InputError(fmt::format("impeller.blade_top_mm = {:g} mm lies above the simulated space, which ends at {:.4g} mm above the base",
                                 c.geometry.blade_top_m * 1e3, top_m * 1e3));
  const double measured_s = c.revolutions * 60 / c.geometry.rpm;
  if (c.sample_interval_s > measured_s / 10)
    throw InputError(
        fmt::format("output.sample_interval_s = {:g} s leaves fewer than 10 samples of the torque in the {:.3g} s of the "
                    "measured revolutions (time.revolutions = {:g} at {:g} rpm)",
                    c.sample_interval_s, measured_s, c.revolutions, c.geometry.rpm));
  if (c.dt_s > 0) check_run_length(c, c.dt_s);
  if (!(c.overlap_warning < c.overlap_error))
    throw InputError(
        fmt::format("guard.overlap_warning = {:g} must be below guard.overlap_error = {:g}", c.overlap_warning, c.overlap_error));
  // The slip law's force is its dashpot (2 zeta sqrt(k_t m*)) capped by
  // friction: without damping it is zero, and the friction keys do nothing.
  if (c.contacts.tangential == kSlipTangential && c.contacts.restitution >= 1 && c.contacts.sliding_friction > 0)
    throw InputError(fmt::format(
        "contact.tangential = \"slip\" with contact.restitution = {:g}: the slip law is the tangential dashpot capped at mu |F_n|, "
        "and with no damping it exerts no friction (contact.sliding_friction = {:g} would do nothing): a restitution below 1, or "
        "tangential = \"history\"",
        c.contacts.restitution, c.contacts.sliding_friction));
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
    w.push_back(
        fmt::format("contact.sliding_friction = {:g}: from about 0.8 (and always from 1) a sphere pushed by a blade along the "
                    "base locks, and the blade, turning at its set speed, crushes it; expect the overlap guard to stop the run",
                    c.contacts.sliding_friction));
  return w;
}

}  // namespace mixstress
