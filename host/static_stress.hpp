#pragma once
// An independent check of the cell stresses in a real bed
// (docs/measurement.md, "the settled bed against its weight"): with the
// impeller at rest, the cell-averaged sigma_zz of every layer of a sector
// between the blades, by each stress estimator, against the overburden (the
// weight of the particles above per unit area) and against Janssen's solution
// for the annulus between hub and vessel with the scene's wall friction fully
// mobilised and the stress ratio K = sigma_rr / sigma_zz measured in the
// same layers; and the static tau_D that follows. Particles belong to the
// layer of their centre, so a layer thinner than a few diameters, and the
// base layer (which holds the whole wall-ordered first row), read their
// share of particle volume, not their own: docs/measurement.md.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bed_config.hpp"
#include "measurement.hpp"
#include "simulation.hpp"

namespace mixstress {

inline constexpr std::array<StressEstimator, 3> kStressEstimators{StressEstimator::full, StressEstimator::normal_only,
                                                                  StressEstimator::per_face};

struct StaticLayer {
  double z_bottom_m = 0, z_top_m = 0;
  double overburden_Pa = 0;  // layer mean of g (mass above z) / (pi R^2): the cells' volumes include the hub
  double janssen_Pa = 0;     // layer mean of Janssen's sigma_zz, the same area basis
  bool above_blades = false;
  // Per estimator (kStressEstimators): compressive sigma_zz (> 0), K, tau_D.
  std::array<double, 3> sigma_zz_Pa{}, K{}, tau_D_Pa{};
};

struct StaticProfile {
  double sector_deg = 0, centre_deg = 0, height_m = 0, wall_friction = 0;
  double K_janssen = 0;  // the full estimator's mean K over the interior layers (not the base's nor the top's)
  int samples = 0;
  std::vector<StaticLayer> layers;
};

namespace detail {

// Layer mean over [z1, z2] of g (mass with centre above z).
inline double layer_overburden(const std::vector<double>& z, const std::vector<double>& mass, double z1, double z2, double g) {
  double integral = 0;
  for (std::size_t i = 0; i < z.size(); ++i) integral += mass[i] * (std::clamp(z[i], z1, z2) - z1);
  return g * integral / (z2 - z1);
}

// Janssen: d sigma/d depth = rho g - (mu K P / A) sigma, sigma(0) = 0, for an
// annulus of area A and wetted perimeter P (hub and vessel walls); the layer
// mean by the midpoint rule.
inline double layer_janssen(double rho_g, double mu_K_P_over_A, double top_m, double z1, double z2) {
  const int steps = 64;
  double sum = 0;
  for (int k = 0; k < steps; ++k) {
    const double depth = std::max(0.0, top_m - (z1 + (k + 0.5) * (z2 - z1) / steps));
    sum += mu_K_P_over_A > 0 ? rho_g / mu_K_P_over_A * (1 - std::exp(-mu_K_P_over_A * depth)) : rho_g * depth;
  }
  return sum / steps;
}

}  // namespace detail

// Steps the bed `samples` x `every` steps with the impeller held at rest,
// summing the cells of one system (sector `sector_deg` centred half-way between
// two blades, `layers` layers and as many annuli up to the bed's height).
template <class Model, class T>
StaticProfile static_stress_profile(Simulation<T, Model>& sim, const BedConfig& c, double height_m, int layers = 6, double sector_deg = 90,
                                    int samples = 20, int every = 50) {
  for (auto& b : sim.bodies()) b.omega_rad_s = 0;
  const MixerGeometry& g = c.geometry;
  StaticProfile out{sector_deg, sim.bodies()[0].angle_rad * 180 / M_PI + 90.0, height_m, c.contacts.sliding_friction, 0, samples, {}};
  const MeasurementSystem sys{sector_deg, out.centre_deg, layers, g.vessel_radius_m, height_m};
  MeasurementRecorder rec({sys}, 360);
  sim.stress_face_basis = {T(std::cos(out.centre_deg * M_PI / 180)), T(std::sin(out.centre_deg * M_PI / 180))};
  for (int s = 0; s < samples; ++s) {
    for (int k = 0; k + 1 < every; ++k) sim.step(StepUse{false, false});
    sim.step(StepUse{true, true});
    rec.sample(0.0, CellInputs<T>{std::int64_t(sim.particles.size()), sim.particles.position.data(), sim.particles.velocity.data(),
                                  sim.particles.inv_mass.data(), sim.contact_stress.data(), sim.contact_stress_alternatives.data()});
  }
  // The weight above each height, from the particles as they rest.
  std::vector<double> z, mass;
  double total_mass = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    z.push_back(sim.particles.position[i].z);
    mass.push_back(1 / sim.particles.inv_mass[i]);
    total_mass += mass.back();
  }
  const double gravity = std::abs(sim.settings().gravity_m_s2.z), full_area = M_PI * g.vessel_radius_m * g.vessel_radius_m;
  const double r_in = g.inner_radius_m(), annulus = M_PI * (g.vessel_radius_m * g.vessel_radius_m - r_in * r_in);
  const double perimeter = 2 * M_PI * (g.vessel_radius_m + r_in);
  const std::vector<double> ze = sys.z_edges();
  const double c0 = std::cos(out.centre_deg * M_PI / 180), s0 = std::sin(out.centre_deg * M_PI / 180);
  for (int layer = 0; layer < layers; ++layer) {
    StaticLayer L;
    L.z_bottom_m = ze[layer];
    L.z_top_m = ze[layer + 1];
    L.above_blades = L.z_bottom_m >= g.blade_top_m;
    L.overburden_Pa = detail::layer_overburden(z, mass, L.z_bottom_m, L.z_top_m, gravity) / full_area;
    for (std::size_t e = 0; e < kStressEstimators.size(); ++e) {
      double rr = 0, zz = 0, tau = 0;
      for (int a = 0; a < layers; ++a) {
        const CellSums& sum = rec.sums(0, 0, layer * layers + a);
        const Mat3<double> sigma = detail::cell_stress(sum, samples, sys.cell_volume_m3(), c0, s0, kStressEstimators[e]);
        rr += sigma.m[0] / layers;
        zz += sigma.m[8] / layers;
        tau += tau_deviatoric_diagonal(sigma) / layers;
      }
      L.sigma_zz_Pa[e] = -zz;
      L.K[e] = zz != 0 ? rr / zz : 0;
      L.tau_D_Pa[e] = tau;
    }
    out.layers.push_back(L);
  }
  // K from the interior layers: the base layer holds the wall-ordered first
  // row, the top one the rough surface.
  int interior = 0;
  for (std::size_t k = 1; k + 1 < out.layers.size(); ++k)
    if (out.layers[k].sigma_zz_Pa[0] > 0) {
      out.K_janssen += out.layers[k].K[0];
      ++interior;
    }
  out.K_janssen = interior > 0 ? out.K_janssen / interior : 0.5;
  // The bed's bulk density over the annulus, its top at the settled height.
  const double rho_g = total_mass * gravity / (annulus * height_m);
  const double mu_K_P_over_A = out.wall_friction * out.K_janssen * perimeter / annulus;
  for (auto& L : out.layers)
    L.janssen_Pa = detail::layer_janssen(rho_g, mu_K_P_over_A, height_m, L.z_bottom_m, L.z_top_m) * annulus / full_area;
  return out;
}

// The profile as a table (stdout of `agitated_bed --static-check`).
inline std::string static_profile_table(const StaticProfile& p) {
  std::string s = fmt::format(
      "static check: impeller at rest; sector {:g} deg centred on {:.1f} deg (between the blades), {} layers to {:.1f} mm, {} "
      "instants;\n  overburden = weight above / (pi R^2); Janssen with wall friction {:g} (fully mobilised) and K = {:.3f} "
      "(full estimator, mean of the interior layers); stresses in kPa, compressive positive\n",
      p.sector_deg, p.centre_deg, p.layers.size(), p.height_m * 1e3, p.samples, p.wall_friction, p.K_janssen);
  s += "  z(mm)        overburden  Janssen  | sigma_zz: full  normal-only  per-face | K: full  normal  face | tau_D: full  normal  face\n";
  for (const auto& L : p.layers) {
    s += fmt::format(
        "  {:5.1f}-{:5.1f}{} {:9.4f}  {:7.4f}  | {:14.4f}  {:11.4f}  {:8.4f} | {:7.3f}  {:6.3f}  {:4.3f} | {:11.4f}  {:6.4f}  {:6.4f}\n",
        L.z_bottom_m * 1e3, L.z_top_m * 1e3, L.above_blades ? ' ' : '*', L.overburden_Pa / 1e3, L.janssen_Pa / 1e3, L.sigma_zz_Pa[0] / 1e3,
        L.sigma_zz_Pa[1] / 1e3, L.sigma_zz_Pa[2] / 1e3, L.K[0], L.K[1], L.K[2], L.tau_D_Pa[0] / 1e3, L.tau_D_Pa[1] / 1e3,
        L.tau_D_Pa[2] / 1e3);
  }
  return s + "  (* a layer reaching below the blades' top: the blades and hub carry part of its weight)\n";
}

}  // namespace mixstress
