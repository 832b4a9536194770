#pragma once
// The bed an agitated-bed run stirs: the scene assembled from the inputs,
// filled and settled, or the settled bed an earlier run with the same
// inputs saved (checked: inside the vessel, a possible solid fraction,
// unchanged since it was settled).
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include "bed_checks.hpp"
#include "bed_config.hpp"
#include "bed_fill.hpp"
#include "bed_geometry.hpp"
#include "bed_run_types.hpp"
#include "hare_materials.hpp"
#include "mixer_scene.hpp"
#include "state_file.hpp"

namespace mixstress {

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
  if (c.skin_over_d > 0) s.settings.skin_m = c.skin_over_d * c.sizes.d_max();
  s.settings.near_shell_fraction = c.near_shell_fraction;
  set_mixer_domain(s, c.sizes.d_max());
  return s;
}

// A half vessel (run.vessel = "half"): the half centred on the
// measurement sectors' centre line, so every sector lies in it.
inline HalfTurnPeriodic bed_half_turn(const BedConfig& c) {
  return mixer_half_turn(bed_geometry(c), c.measurement.centre_deg * M_PI / 180);
}

template <class Model, class T>
void build_bed_scene(Simulation<T, Model>& sim, const BedConfig& c) {
  build_mixer_scene(sim, bed_scene(c));
  if (c.half_vessel()) sim.set_half_turn_periodic(bed_half_turn(c));
}

// The share of the vessel a bed fills: 1, or 1/2 for a half vessel (its
// mass, the annulus its height is measured over).
inline double vessel_share(const BedConfig& c) { return c.half_vessel() ? 0.5 : 1.0; }

// Bed height: the solid fraction is measured in horizontal slices one median
// diameter thick (particle volume by centre, annulus between impeller core and
// vessel); the bulk value is the mean over the slices from 2 d to half of the
// highest centre; the height is where the slice value falls to half the bulk,
// interpolated. The solid fraction is the solid volume over the annulus
// volume up to that height.
template <class Model>
void measure_bed(const Simulation<double, Model>& sim, const BedConfig& c, SettledBed& out) {
  const double R = c.geometry.vessel_radius_m, ri = c.geometry.inner_radius_m(), dz = c.sizes.median_diameter_m;
  const double area = M_PI * (R * R - ri * ri) * vessel_share(c);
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
  for (int k = 2; (k + 1) * dz <= 0.5 * zmax; ++k) {
    bulk += vol[k] / (area * dz);
    ++nb;
  }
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
namespace detail {
// Why the saved settled bed `out.file` (loaded into sim) cannot be reused
// ("" if it can): not loadable, outside the vessel, an impossible solid
// fraction, or positions changed since it was settled.
template <class Model>
std::string saved_bed_problem(Simulation<double, Model>& sim, const BedConfig& c, const std::string& key, SettledBed& out) {
  // (The digest is of the positions as the file holds them: loading may
  // reorder the particles.)
  std::uint64_t stored_digest = 0, file_digest = 1;
  try {
    load_state(sim, out.file, key, [&](const h5::File& f) {
      if (f.has("settled/position_digest")) stored_digest = f.read_scalar<std::uint64_t>("settled/position_digest");
      std::vector<Vec3<double>> x(sim.particles.size());
      f.read("particles/position", &x.data()->x, x.size(), 3);
      file_digest = position_digest(x);
    });
    measure_bed(sim, c, out);
    const std::string why = settled_bed_problem(sim, c, out);
    if (why.empty() && stored_digest != file_digest) return "its particle positions were changed after it was settled";
    return why;
  } catch (const InputError& e) {
    return e.what();  // a corrupt file: a cache, so settle again
  }
}

// Settling at its time cap: a warning if the bed is nearly still, an error
// if it still moves with more than the energy of a fall through one median
// diameter.
template <class Model>
void check_settling_at_cap(const Simulation<double, Model>& sim, const BedConfig& c, const SettleReport& st, SettledBed& out) {
  double mass = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) mass += 1 / sim.particles.inv_mass[i];
  const double fall_J = mass / double(sim.particles.size()) * 9.81 * c.sizes.median_diameter_m;
  const std::string what = fmt::format(
      "settling stopped at its time cap settle.max_time_s = {:g} s with a kinetic energy of {:.3g} J per particle, above its "
      "target settle.ke_per_particle_J = {:.3g} J",
      c.settle_max_s, st.ke_per_particle_J, c.settle_ke_J);
  if (st.ke_per_particle_J > fall_J)
    throw RunError(
        fmt::format("the bed did not settle: {} and above a fall through one diameter ({:.3g} J): raise "
                    "settle.max_time_s",
                    what, fall_J));
  out.warnings.push_back(what + "; the bed is taken as settled");
}

// Fills (or continues a partial settling) and settles; saves the settled
// bed, or the partial one if stop() interrupted it.
template <class Model>
void fill_and_settle(Simulation<double, Model>& sim, const BedConfig& c, const std::string& key, SettledBed& out,
                     const SettleProgress& progress, const std::function<bool()>& stop) {
  const std::string partial_key = key + " partial";
  if (state_key(out.partial_file) == partial_key) {
    load_state(sim, out.partial_file, partial_key);
    out.continued = true;
  } else {
    const auto diameters = draw_diameters(c.sizes, c.contacts.density_kg_m3, c.bed_mass_kg * vessel_share(c), 0, std::uint64_t(c.seed));
    if (c.half_vessel()) {
      place_on_lattice(sim, bed_geometry(c), diameters, c.contacts.density_kg_m3, kParticle, std::uint64_t(c.seed),
                       half_vessel_lattice(bed_half_turn(c), lattice_spacing(c.sizes.d_max())));
    } else {
      fill_mixer(sim, bed_scene(c), diameters, std::uint64_t(c.seed));
    }
    sim.prepare();  // (a loaded state is ready as saved: preparing again would change the rebuild schedule)
  }
  const auto report = [&](const Simulation<double, Model>& s, double ke) {
    if (progress) progress(s.time_s, ke);
  };
  const SettleReport st = settle<double, Model>(sim, c.settle_ke_J, c.settle_max_s, 2000, report, 0.0, stop);
  out.settle_time_s = st.time_s;
  out.ke_per_particle_J = st.ke_per_particle_J;
  out.converged = st.converged;
  if (st.interrupted) {
    save_state(sim, out.partial_file, partial_key);
    out.interrupted = true;
    return;
  }
  if (!st.converged) check_settling_at_cap(sim, c, st, out);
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
}  // namespace detail

template <class Model>
SettledBed settled_bed(Simulation<double, Model>& sim, const BedConfig& c, const SettleProgress& progress = nullptr,
                       const std::function<bool()>& stop = nullptr) {
  SettledBed out;
  const std::string key = settled_bed_key(c);
  std::filesystem::create_directories(c.settled_dir);
  const std::string stem = fmt::format("settled-{:016x}", fnv1a(key));
  out.file = (std::filesystem::path(c.settled_dir) / (stem + ".h5")).string();
  out.partial_file = (std::filesystem::path(c.settled_dir) / (stem + ".partial.h5")).string();
  if (state_key(out.file) == key) {
    const std::string why = detail::saved_bed_problem(sim, c, key, out);
    if (why.empty()) {
      out.reused = true;
      return out;
    }
    out.warnings.push_back(fmt::format("the saved bed {} is not a settled bed ({}): settling anew", out.file, why));
    sim = Simulation<double, Model>(3);
    build_bed_scene(sim, c);
  }
  detail::fill_and_settle(sim, c, key, out, progress, stop);
  return out;
}

// A bed for a float run (run.precision) is settled in double, the same bed
// as the double run's (its key has no precision), and read back converted:
// float and double then stir the same bed.
template <class Model>
SettledBed settled_bed(Simulation<float, Model>& sim, const BedConfig& c, const SettleProgress& progress = nullptr,
                       const std::function<bool()>& stop = nullptr) {
  Simulation<double, Model> settled_in_double(3);
  build_bed_scene(settled_in_double, c);
  SettledBed out = settled_bed(settled_in_double, c, progress, stop);
  if (!out.interrupted) load_state(sim, out.file, settled_bed_key(c), nullptr, true);
  return out;
}

}  // namespace mixstress
