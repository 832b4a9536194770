#pragma once
// The measurement systems' results (spec sections 4-6): the recorder's sums
// (host/measurement_recorder.hpp) turned into time-averaged stresses, tau_D,
// sqrt(J2), v_theta, strain rates, strains, mass fractions and the attrition
// W of one revolution, by the run's chosen estimators; and W, the largest
// cell tau_D and strain per revolution by every other estimator beside them.
// The choices the spec leaves open are in docs/measurement.md.
#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "kernels/stress_invariants.hpp"
#include "measurement_recorder.hpp"
#include "strain_rate.hpp"

namespace mixstress {

// What one measurement system reports. Per-interval arrays are interval-major
// (entry n * cells + c).
struct SystemResult {
  MeasurementSystem system;
  int intervals = 0;
  std::vector<double> theta_imp_deg;  // impeller angle (blade 1 tip from the sector centre line) mid-interval
  std::vector<double> tau_D_Pa, sqrt_J2_Pa, v_theta_m_s, strain_rate_1_s, strain, mass_fraction, particles;
  std::vector<std::int32_t> empty;  // 1: no particle in the cell during the interval
  // Per cell, over the revolution: means over the intervals, strain summed.
  std::vector<double> cell_tau_D_Pa, cell_sqrt_J2_Pa, cell_strain_per_rev, cell_particles_mean;
  double particles_per_cell_mean = 0;   // N_p,ave
  double W_one_revolution_percent = 0;  // intervals counted from theta_imp = 0
  // W_I=1 with the attrition sum begun at interval o instead (o = 0..intervals-1):
  // how much the cumulative form depends on the origin.
  std::vector<double> W_by_origin_percent;
  int empty_cell_intervals = 0;  // of the sampled intervals
  int sampled_intervals = 0;
  std::size_t cells() const { return std::size_t(system.divisions) * system.divisions; }
};

// The system the method's headline is given for (theta_sec 25 deg, n_d 3),
// or the nearest there is (0 if none).
inline std::size_t headline_system(const std::vector<SystemResult>& ms) {
  std::size_t best = 0;
  double score = INFINITY;
  for (std::size_t k = 0; k < ms.size(); ++k) {
    const double d = std::abs(ms[k].system.sector_deg - 25) + 10.0 * std::abs(ms[k].system.divisions - 3);
    if (d < score) score = d, best = k;
  }
  return best;
}

namespace detail {

// A cell's mean stress over `samples` instants by the estimator, in the
// cells' (r, theta, z) basis (c, sn: of the sectors' centre angle).
inline Mat3<double> cell_stress(const CellSums& sum, double samples, double volume, double c, double sn, StressEstimator estimator) {
  Mat3<double> sigma{};
  if (estimator == StressEstimator::per_face) {
    // Already in that basis, diagonal only.
    for (int q = 0; q < 3; ++q) sigma.m[4 * q] = sum.face_stress_Nm[q] / (samples * volume);
    return sigma;
  }
  const double* lab = estimator == StressEstimator::full ? sum.stress_Nm : sum.normal_stress_Nm;
  for (int q = 0; q < 9; ++q) sigma.m[q] = lab[q] / (samples * volume);
  return to_cylindrical(sigma, c, sn);
}

// tau_D and sqrt(J2) of that stress.
inline std::pair<double, double> cell_stress_measures(const CellSums& sum, double samples, double volume, double c, double sn,
                                                      StressEstimator estimator) {
  const Mat3<double> cyl = cell_stress(sum, samples, volume, c, sn, estimator);
  return {tau_deviatoric_diagonal(cyl), sqrt_j2(cyl)};
}

// Where the cells' velocities sit when placed at the cell centres: the
// annulus's volume-weighted mean radius and the layer's mid-height.
inline void cell_centres(const MeasurementSystem& sys, std::vector<double>& r, std::vector<double>& z) {
  const auto re = sys.r_edges(), ze = sys.z_edges();
  const int n = sys.divisions;
  for (int k = 0; k < n * n; ++k) {
    const double r1 = re[k % n], r2 = re[k % n + 1];
    r[k] = 2.0 / 3.0 * (r2 * r2 * r2 - r1 * r1 * r1) / (r2 * r2 - r1 * r1);
    z[k] = 0.5 * (ze[k / n] + ze[k / n + 1]);
  }
}

// Interval k's stresses, velocities, strain rates, strains and mass fractions.
inline void analyse_interval(const MeasurementRecorder& rec, int s, int k, double dt_interval, const EstimatorChoice& choice,
                             SystemResult& out) {
  const MeasurementSystem& sys = out.system;
  const int n = sys.divisions, cells = n * n;
  const double volume = sys.cell_volume_m3();
  const double c = std::cos(sys.centre_deg * M_PI / 180), sn = std::sin(sys.centre_deg * M_PI / 180);
  const double samples = rec.samples(k);
  if (samples > 0) ++out.sampled_intervals;
  double sector_mass = 0;
  std::vector<double> v_theta(cells, 0.0), mass(cells, 0.0), r_mean(cells, 0.0), z_mean(cells, 0.0);
  std::vector<unsigned char> filled(cells, 0);
  for (int cell = 0; cell < cells; ++cell) {
    const CellSums& sum = rec.sums(k, s, cell);
    const std::size_t e = std::size_t(k) * cells + cell;
    if (samples == 0 || sum.mass_kg <= 0) {
      out.empty[e] = 1;
      if (samples > 0) ++out.empty_cell_intervals;
      continue;
    }
    filled[cell] = 1;
    std::tie(out.tau_D_Pa[e], out.sqrt_J2_Pa[e]) = cell_stress_measures(sum, samples, volume, c, sn, choice.stress);
    v_theta[cell] = sum.mass_v_theta / sum.mass_kg;
    r_mean[cell] = sum.mass_r / sum.mass_kg;
    z_mean[cell] = sum.mass_z / sum.mass_kg;
    mass[cell] = sum.mass_kg / samples;
    out.particles[e] = sum.count / samples;
    sector_mass += mass[cell];
  }
  if (choice.velocity == StrainVelocity::cell_centre) cell_centres(sys, r_mean, z_mean);
  const auto gamma = strain_rate(n, r_mean, z_mean, v_theta, filled, choice.stencil).gamma_dot;
  for (int cell = 0; cell < cells; ++cell) {
    const std::size_t e = std::size_t(k) * cells + cell;
    out.v_theta_m_s[e] = v_theta[cell];
    out.strain_rate_1_s[e] = gamma[cell];
    out.strain[e] = gamma[cell] * dt_interval;
    out.mass_fraction[e] = sector_mass > 0 ? mass[cell] / sector_mass : 0;
  }
}

// Means over the sampled intervals (all of them once a whole revolution is
// measured), strain summed, and N_p,ave.
inline void cell_means(const MeasurementRecorder& rec, SystemResult& out) {
  const int cells = int(out.cells()), ni = out.intervals;
  out.cell_tau_D_Pa.assign(cells, 0);
  out.cell_sqrt_J2_Pa.assign(cells, 0);
  out.cell_strain_per_rev.assign(cells, 0);
  out.cell_particles_mean.assign(cells, 0);
  const double sampled = std::max(1, out.sampled_intervals);
  for (int k = 0; k < ni; ++k) {
    if (rec.samples(k) == 0) continue;
    for (int cell = 0; cell < cells; ++cell) {
      const std::size_t e = std::size_t(k) * cells + cell;
      out.cell_tau_D_Pa[cell] += out.tau_D_Pa[e] / sampled;
      out.cell_sqrt_J2_Pa[cell] += out.sqrt_J2_Pa[e] / sampled;
      out.cell_strain_per_rev[cell] += out.strain[e];
      out.cell_particles_mean[cell] += out.particles[e] / sampled;
    }
  }
  for (double p : out.cell_particles_mean) out.particles_per_cell_mean += p / cells;
}

}  // namespace detail

// Turns the sums of system s into its report, by the estimators of `choice`.
// omega_rad_s gives the duration of an interval (the strain of an interval
// is gamma_dot times it).
inline SystemResult analyse(const MeasurementRecorder& rec, int s, double omega_rad_s, const AttritionLaw& law,
                            const EstimatorChoice& choice = {}) {
  SystemResult out;
  out.system = rec.systems()[s];
  const int cells = int(out.cells()), ni = rec.intervals();
  out.intervals = ni;
  const std::size_t total = std::size_t(ni) * cells;
  for (auto* v : {&out.tau_D_Pa, &out.sqrt_J2_Pa, &out.v_theta_m_s, &out.strain_rate_1_s, &out.strain, &out.mass_fraction, &out.particles})
    v->assign(total, 0.0);
  out.empty.assign(total, 0);
  const double dt_interval = omega_rad_s > 0 ? rec.interval_rad() / omega_rad_s : 0;
  for (int k = 0; k < ni; ++k) {
    out.theta_imp_deg.push_back((k + 0.5) * rec.interval_rad() * 180 / M_PI);
    detail::analyse_interval(rec, s, k, dt_interval, choice, out);
  }
  if (choice.sum == AttritionSum::interval_powers) {
    // Independent of the origin: every origin gives the same W.
    out.W_one_revolution_percent = attrition_interval_powers(law, cells, ni, out.mass_fraction, out.tau_D_Pa, out.strain);
    out.W_by_origin_percent.assign(ni, out.W_one_revolution_percent);
  } else {
    out.W_one_revolution_percent = attrition_one_revolution(law, cells, ni, out.mass_fraction, out.tau_D_Pa, out.strain);
    for (int o = 0; o < ni; ++o)
      out.W_by_origin_percent.push_back(attrition_one_revolution(law, cells, ni, out.mass_fraction, out.tau_D_Pa, out.strain, o));
  }
  detail::cell_means(rec, out);
  return out;
}

}  // namespace mixstress
