#pragma once
// The rod mixer of ../shared/spec/rod-mixer.md: sphero-cylinders in a
// cylindrical vessel stirred by flat radial blades on a hub, the reference
// case as defaults. The scene's inputs (RodMixerConfig), its assembly in a
// RodSimulation (materials, vessel and impeller through add_mixer, the
// rods placed at random clear of the impeller), the key of its settled bed,
// and where in the vessel a rod is (radius, height, angle ahead of the
// blade behind it).
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "errors.hpp"
#include "hare_contacts.hpp"
#include "mixer_geometry.hpp"
#include "mixer_scene.hpp"
#include "rod_box.hpp"
#include "rod_simulation.hpp"
#include "rod_stress_sampler.hpp"

namespace mixstress {

// Four flat blades at 90 deg from the hub (7 mm) to 45.5 mm, 16 mm tall from
// 1 mm above the base, 3 mm thick; vessel 47 mm; 30 rpm.
inline MixerGeometry rod_mixer_geometry() {
  MixerGeometry g;
  g.vessel_radius_m = 0.047;
  g.blade = BladeShape::flat;
  g.blade_count = 4;
  g.hub_radius_m = 0.007;
  g.blade_root_radius_m = 0.007;
  g.tip_radius_m = 0.0455;
  g.blade_bottom_m = 0.001;
  g.blade_top_m = 0.017;
  g.blade_thickness_m = 0.003;
  g.tip_angle_deg = 0;
  g.shaft_radius_m = 0.005;
  g.shaft_bottom_m = 0.017;
  g.shaft_top_m = 0.3;  // set from the fill's height (build_rod_mixer)
  g.rpm = 30;
  return g;
}

struct RodMixerConfig {
  MixerGeometry geometry = rod_mixer_geometry();
  double diameter_m = 3e-3, aspect_ratio = 3, density_kg_m3 = 1500, fill_mass_kg = 0.16;
  // Linear spring-dashpot with tangential history.
  double kn_rod_N_m = 1.2e5, kt_rod_N_m = 9.9e4;
  double kn_vessel_N_m = 4.5e5, kt_vessel_N_m = 3.7e5, kn_impeller_N_m = 8.5e5, kt_impeller_N_m = 7.0e5;
  double restitution = 0.42, friction_rod = 0.3, friction_wall = 0.3;
  double dt_fraction = 0.05;  // of the shortest contact time
  double settle_max_s = 2, ke_per_rod_J = 1e-9;
  double max_spinup_revolutions = 6, torque_tolerance = 0.05, measured_revolutions = 2;
  double sample_interval_s = 1e-3;
  RodStressSettings stress;
  double tail_quantile = 0.9;
  std::uint64_t seed = 1;

  double radius_m() const { return 0.5 * diameter_m; }
  double half_length_m() const { return 0.5 * (aspect_ratio - 1) * diameter_m; }
  double rod_length_m() const { return aspect_ratio * diameter_m; }
  double rod_mass_kg() const { return density_kg_m3 * capsule_volume(radius_m(), half_length_m()); }
  std::size_t rod_count() const { return std::size_t(std::llround(fill_mass_kg / rod_mass_kg())); }
};

// The loose fill's top: the rods are placed above the blades up to where
// they would have a solid fraction of 0.15 (place_rods_in_vessel).
inline double loose_fill_top_m(const RodMixerConfig& c) {
  const MixerGeometry& g = c.geometry;
  const double r = c.radius_m(), a = c.half_length_m(), gap = 0.05 * c.diameter_m, R = g.vessel_radius_m;
  const double r_in = g.shaft_radius_m, z_lo = g.blade_top_m + gap;
  return z_lo + std::max(2 * (a + r + gap), double(c.rod_count()) * capsule_volume(r, a) / (0.15 * M_PI * (R * R - r_in * r_in)));
}

// Beyond this, memory and hours a step: refused before the placing.
inline constexpr double kMaxMixerRods = 2e6;

inline void check_rod_mixer(const RodMixerConfig& c) {
  validate(c.geometry);
  if (c.rod_count() < 1) throw InputError(fmt::format("--fill-kg {} kg is less than one rod ({:.4g} kg)", c.fill_mass_kg, c.rod_mass_kg()));
  if (double(c.rod_count()) > kMaxMixerRods)
    throw InputError(fmt::format("--fill-kg {:g} kg makes {} rods, more than the {:g} this program takes: larger rods or less fill",
                                 c.fill_mass_kg, c.rod_count(), kMaxMixerRods));
  // An overfilled vessel: rods placed so high cannot settle in the time allowed.
  const double top_m = loose_fill_top_m(c), fall_s = std::sqrt(2 * top_m / 9.81);
  if (fall_s > 0.8 * c.settle_max_s)
    throw InputError(
        fmt::format("--fill-kg {:g} kg: the loose fill of {} rods reaches {:.3g} m, and a fall from there takes {:.2g} s, "
                    "too long for --settle-max-s {:g} s: less fill, or a longer settling",
                    c.fill_mass_kg, c.rod_count(), top_m, fall_s, c.settle_max_s));
  // Too few samples for a distribution or a mean (the agitated bed's rule).
  const double measured_s = c.measured_revolutions * 60 / c.geometry.rpm;
  if (c.sample_interval_s > measured_s / 10)
    throw InputError(
        fmt::format("--sample-ms {:g} ms leaves fewer than 10 samples in the {:.3g} s of the measured revolutions "
                    "(--measured-rev {:g} at --rpm {:g}): at most {:.3g} ms, or more revolutions",
                    c.sample_interval_s * 1e3, measured_s, c.measured_revolutions, c.geometry.rpm, measured_s / 10 * 1e3));
  const double annulus = c.geometry.vessel_radius_m - std::max(c.geometry.hub_radius_m, c.geometry.shaft_radius_m);
  if (c.rod_length_m() + 2 * 0.05 * c.diameter_m >= annulus)
    throw InputError(fmt::format("rods {:.4g} mm long do not fit in the {:.4g} mm between the shaft and the vessel wall",
                                 c.rod_length_m() * 1e3, annulus * 1e3));
}

// Rods at random positions and orientations above the blades, inside the
// vessel and clear of the shaft (random_sequential_rods), up to a height
// where they would have a solid fraction of 0.15. Sets fill_top_m.
inline std::vector<RodPlacement> place_rods_in_vessel(const RodMixerConfig& c, double& fill_top_m) {
  const MixerGeometry& g = c.geometry;
  const double r = c.radius_m(), a = c.half_length_m(), gap = 0.05 * c.diameter_m, R = g.vessel_radius_m;
  const double r_in = g.shaft_radius_m, z_lo = g.blade_top_m + gap;
  const std::size_t n = c.rod_count();
  double H = loose_fill_top_m(c);  // (raised if the rods do not fit)
  std::vector<RodPlacement> rods =
      random_sequential_rods(n, a, r, gap, c.seed, H, [&](SplitMix64& rng, Vec3<double> e, double h, Vec3<double>& x) {
        const double ez = a * std::abs(e.z) + r + gap;
        const double rho = std::sqrt(rng.uniform(r_in * r_in, R * R)), theta = rng.uniform(0, 2 * M_PI);
        x = {rho * std::cos(theta), rho * std::sin(theta), rng.uniform(z_lo + ez, std::max(z_lo + ez, h - ez))};
        if (x.z + ez > h) return false;
        for (double s : {-a, a}) {  // the distance from the axis is convex along the rod: largest at an end
          const Vec3<double> p = x + s * e;
          if (std::hypot(p.x, p.y) + r + gap > R) return false;
        }
        // Closest approach of the axis segment to the z axis.
        const double exy2 = e.x * e.x + e.y * e.y;
        const double t = exy2 > 0 ? std::clamp(-(x.x * e.x + x.y * e.y) / exy2, -a, a) : 0.0;
        return std::hypot(x.x + t * e.x, x.y + t * e.y) >= r_in + r + gap;
      });
  fill_top_m = H;
  return rods;
}

// Materials 0 (rods), kVessel, kImpeller; the vessel and the impeller at
// rest (the run turns it after settling), the shaft up to a rod length
// above the fill, the domain around it all; the rods placed. Returns the
// impeller's body index.
template <class T, class Model>
int build_rod_mixer(RodSimulation<T, Model>& sim, RodMixerConfig& c) {
  check_rod_mixer(c);
  using Params = typename Model::Params;
  const auto pair = [&](double kn, double kt, double mu) {
    Params m;
    m.normal.stiffness_N_m = kn;
    m.tangential.stiffness_N_m = kt;
    m.damping.restitution = c.restitution;
    m.tangential.sliding_friction = mu;
    return m;
  };
  sim.table.set(kParticle, kParticle, pair(c.kn_rod_N_m, c.kt_rod_N_m, c.friction_rod));
  sim.table.set(kParticle, kVessel, pair(c.kn_vessel_N_m, c.kt_vessel_N_m, c.friction_wall));
  sim.table.set(kParticle, kImpeller, pair(c.kn_impeller_N_m, c.kt_impeller_N_m, c.friction_wall));
  for (int w : {kVessel, kImpeller})  // walls never meet walls
    for (int v : {kVessel, kImpeller}) sim.table.set(w, v, pair(c.kn_vessel_N_m, c.kt_vessel_N_m, c.friction_wall));
  sim.edit_settings().dt_fraction_of_contact_time = c.dt_fraction;
  double fill_top_m = 0;
  const std::vector<RodPlacement> rods = place_rods_in_vessel(c, fill_top_m);
  c.geometry.shaft_top_m = fill_top_m + c.rod_length_m();
  const double margin = c.diameter_m, R = c.geometry.vessel_radius_m + margin;
  sim.set_domain({-R, -R, -margin}, {R, R, c.geometry.shaft_top_m + margin});
  const int body = add_mixer(sim, c.geometry, kVessel, kImpeller);
  sim.bodies()[std::size_t(body)].omega_rad_s = 0;
  for (const RodPlacement& p : rods)
    sim.add_rod(p.centre, {0, 0, 0}, {0, 0, 0}, p.orientation, c.radius_m(), c.half_length_m(), c.density_kg_m3, kParticle);
  return body;
}

// Every input that shapes the settled bed (not the speed, nor what is
// measured after): the inputs part of the settled bed's key, of its
// settling checkpoint's and of a run's.
inline std::string rod_mixer_bed_inputs(const RodMixerConfig& c) {
  const MixerGeometry& g = c.geometry;
  return fmt::format(
      "vessel={} blades={} hub={} root={} tip={} z={}..{} t={} shaft={} d={} ar={} rho={} mass={} kn={},{},{} "
      "kt={},{},{} e={} mu={},{} dt_fraction={} settle_max={} ke={} seed={}",
      g.vessel_radius_m, g.blade_count, g.hub_radius_m, g.blade_root_radius_m, g.tip_radius_m, g.blade_bottom_m, g.blade_top_m,
      g.blade_thickness_m, g.shaft_radius_m, c.diameter_m, c.aspect_ratio, c.density_kg_m3, c.fill_mass_kg, c.kn_rod_N_m, c.kn_vessel_N_m,
      c.kn_impeller_N_m, c.kt_rod_N_m, c.kt_vessel_N_m, c.kt_impeller_N_m, c.restitution, c.friction_rod, c.friction_wall, c.dt_fraction,
      c.settle_max_s, c.ke_per_rod_J, c.seed);
}
inline std::string rod_mixer_settled_key(const RodMixerConfig& c) { return "rod_mixer settled v1 " + rod_mixer_bed_inputs(c); }

// Where a rod is: radius and height of its centre, and the angle ahead of
// the blade behind it in the turning direction (anticlockwise), in
// [0, 2 pi / blades): small = just in front of a blade's face.
struct VesselPlace {
  double r_m, z_m, ahead_rad;
};
inline VesselPlace vessel_place(Vec3<double> x, double impeller_angle_rad, int blades) {
  const double sector = 2 * M_PI / blades;
  double d = std::fmod(std::atan2(x.y, x.x) - impeller_angle_rad, sector);
  if (d < 0) d += sector;
  return {std::hypot(x.x, x.y), x.z, d};
}

// Where the high stresses are: of the rod-samples above a threshold and of
// all, the fractions in the base layer (centre below one diameter), in
// front of a blade (within a third of the blade sector ahead of it) and in
// the outer radial third of the vessel.
struct StressPlaces {
  std::int64_t high = 0, all = 0;
  double base_high = 0, front_high = 0, outer_high = 0;
  double base_all = 0, front_all = 0, outer_all = 0;
};
inline StressPlaces stress_places(const std::vector<RodStressPeak>& peaks, const std::vector<VesselPlace>& places, double threshold_Pa,
                                  const MixerGeometry& g, double diameter_m) {
  StressPlaces s;
  const double sector = 2 * M_PI / g.blade_count;
  for (std::size_t k = 0; k < peaks.size(); ++k) {
    const VesselPlace& p = places[k];
    const bool base = p.z_m < diameter_m, front = p.ahead_rad<sector / 3, outer = p.r_m> 2 * g.vessel_radius_m / 3;
    const bool high = peaks[k].stress_Pa > threshold_Pa;
    ++s.all;
    s.base_all += base, s.front_all += front, s.outer_all += outer;
    if (!high) continue;
    ++s.high;
    s.base_high += base, s.front_high += front, s.outer_high += outer;
  }
  const double h = double(std::max<std::int64_t>(s.high, 1)), a = double(std::max<std::int64_t>(s.all, 1));
  s.base_high /= h, s.front_high /= h, s.outer_high /= h;
  s.base_all /= a, s.front_all /= a, s.outer_all /= a;
  return s;
}

}  // namespace mixstress
