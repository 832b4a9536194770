#pragma once
// Measurement systems of the agitated bed (spec sections 4-6): every system's
// cells are summed in one pass over the particles at each sampling instant
// (kernels/measurement_cells.hpp); the sums are kept per interval of impeller
// rotation (default 5 deg), phase-averaged over the measured revolutions, and
// turned at the end into time-averaged stresses, tau_D, sqrt(J2), v_theta,
// strain rates, strains, mass fractions and the attrition W of one revolution.
// The choices the spec leaves open are in docs/measurement.md.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "attrition.hpp"
#include "errors.hpp"
#include "kernels/measurement_cells.hpp"
#include "openmp/cell_sums.hpp"
#include "kernels/stress_invariants.hpp"
#include "strain_rate.hpp"

namespace mixstress {

struct MeasurementConfig {
  std::vector<double> sectors_deg{10, 25, 40};
  std::vector<double> divisions{2, 3, 4};  // integers (doubles for the parameter table)
  double centre_deg = 0;                   // lab angle of the sectors' centre line
  double height_m = 0;                     // cell grid height; 0: the settled bed height
  double interval_deg = 5;                 // of impeller rotation; must divide 360
  double sample_steps = 100;               // sampling instants every this many steps
  double report_cell = 1;                  // cell (1-based) whose tau_D against angle is printed
  AttritionLaw law;
};

struct MeasurementSystem {
  double sector_deg = 25, centre_deg = 0;
  int divisions = 3;
  double radius_m = 0.047, height_m = 0.05;

  SectorCells cells() const { return SectorCells::make(sector_deg * M_PI / 180, centre_deg * M_PI / 180, divisions, radius_m, height_m); }
  std::string name() const { return fmt::format("theta_sec {:g} deg, n_d {}", sector_deg, divisions); }
  std::vector<double> r_edges() const {
    std::vector<double> r(divisions + 1);
    for (int i = 0; i <= divisions; ++i) r[i] = radius_m * std::sqrt(double(i) / divisions);
    return r;
  }
  std::vector<double> z_edges() const {
    std::vector<double> z(divisions + 1);
    for (int i = 0; i <= divisions; ++i) z[i] = height_m * i / divisions;
    return z;
  }
  // Every cell has the same volume: sector/2 (R^2/n) (H/n).
  double cell_volume_m3() const { return 0.5 * sector_deg * M_PI / 180 * radius_m * radius_m / divisions * height_m / divisions; }
};

// The systems of a configuration: every sector angle with every division count.
inline std::vector<MeasurementSystem> measurement_systems(const MeasurementConfig& m, double radius_m, double height_m) {
  std::vector<MeasurementSystem> out;
  for (double s : m.sectors_deg)
    for (double d : m.divisions) out.push_back({s, m.centre_deg, static_cast<int>(d), radius_m, height_m});
  return out;
}

inline void validate(const MeasurementConfig& m) {
  if (m.sectors_deg.empty() || m.divisions.empty()) throw InputError("measurement: at least one sector angle and one division count");
  for (double s : m.sectors_deg)
    if (!(s > 0 && s < 180))
      throw InputError(fmt::format("measurement.sectors_deg (--sectors-deg): {} deg is out of range (0, 180) deg", s));
  for (double d : m.divisions)
    if (!(d >= 1 && d <= 20 && d == std::floor(d)))
      throw InputError(fmt::format("measurement.divisions (--divisions): {} must be an integer in [1, 20]", d));
  const double n = 360 / m.interval_deg;
  if (!(std::abs(n - std::round(n)) < 1e-9))
    throw InputError(fmt::format("measurement.interval_deg (--interval-deg) = {} deg must divide 360 deg (e.g. 1, 2.5, 5, 7.5, 10, 15)",
                                 m.interval_deg));
  int most = 0;
  for (double d : m.divisions) most = std::max(most, int(d * d));
  if (m.report_cell > most)
    throw InputError(
        fmt::format("measurement.report_cell (--report-cell) = {} is beyond the largest grid's {} cells", m.report_cell, most));
}

// Sums over the sampling instants, per interval of the revolution and cell.
class MeasurementRecorder {
 public:
  MeasurementRecorder() = default;
  MeasurementRecorder(std::vector<MeasurementSystem> systems, double interval_deg) : systems_(std::move(systems)) {
    intervals_ = static_cast<int>(std::lround(360 / interval_deg));
    interval_rad_ = 2 * M_PI / intervals_;
    origin_rad_ = systems_.empty() ? 0 : systems_[0].centre_deg * M_PI / 180;
    for (const auto& s : systems_) {
      if (s.centre_deg != systems_[0].centre_deg) throw InputError("measurement: every system's sectors share one centre line");
      offset_.push_back(total_cells_);
      grids_.push_back(s.cells());
      total_cells_ += s.cells().cells();
    }
    sums_.assign(std::size_t(intervals_) * total_cells_, CellSums{});
    samples_.assign(intervals_, 0);
    instant_.resize(total_cells_);
  }
  const std::vector<MeasurementSystem>& systems() const { return systems_; }
  int intervals() const { return intervals_; }
  double interval_rad() const { return interval_rad_; }
  // Where the measurement began (for the record: the intervals do not
  // depend on it).
  void start(double impeller_angle_rad) { start_angle_rad_ = impeller_angle_rad; }
  double start_angle_rad() const { return start_angle_rad_; }
  // Interval k holds theta_imp in [k, k + 1) interval angles, theta_imp the
  // impeller angle from the instant blade 1's tip lies on the sectors'
  // centre line (the method's theta_imp = 0): a property of the bed's
  // cycle, not of when the measurement began.
  int interval_of(double impeller_angle_rad) const {
    double turned = std::fmod(impeller_angle_rad - origin_rad_, 2 * M_PI);
    if (turned < 0) turned += 2 * M_PI;
    return std::min(intervals_ - 1, std::max(0, static_cast<int>(turned / interval_rad_)));
  }

  // One sampling instant (contact_stress: per-particle sum f (x) l of the step).
  template <class T>
  void sample(double impeller_angle_rad, std::int64_t n, const Vec3<T>* position, const Vec3<T>* velocity, const T* inv_mass,
              const Mat3<T>* contact_stress) {
    const auto t0 = std::chrono::steady_clock::now();
    sum_cells<T>(grids_, offset_, n, position, velocity, inv_mass, contact_stress, scratch_, instant_);
    const int k = interval_of(impeller_angle_rad);
    for (int c = 0; c < total_cells_; ++c) sums_[std::size_t(k) * total_cells_ + c] += instant_[c];
    samples_[k] += 1;
    reduction_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++sample_count_;
  }
  const CellSums& sums(int interval, int system, int cell) const {
    return sums_[std::size_t(interval) * total_cells_ + offset_[system] + cell];
  }
  double samples(int interval) const { return samples_[interval]; }
  double reduction_seconds() const { return reduction_s_; }
  std::int64_t sample_count() const { return sample_count_; }

  // Flat state for checkpoints (the systems come from the configuration).
  std::vector<double> state() const {
    std::vector<double> v{start_angle_rad_};
    v.insert(v.end(), samples_.begin(), samples_.end());
    for (const auto& c : sums_) {
      v.insert(v.end(), c.stress_Nm, c.stress_Nm + 9);
      v.insert(v.end(), {c.count, c.mass_kg, c.mass_v_theta, c.mass_r, c.mass_z});
    }
    return v;
  }
  void restore(const std::vector<double>& v) {
    const std::size_t need = 1 + samples_.size() + sums_.size() * CellSums::kValues;
    if (v.size() != need) throw RunError(fmt::format("checkpoint: measurement state has {} values, expected {}", v.size(), need));
    std::size_t p = 0;
    start_angle_rad_ = v[p++];
    for (auto& s : samples_) s = v[p++];
    for (auto& c : sums_) {
      for (double& x : c.stress_Nm) x = v[p++];
      c.count = v[p++];
      c.mass_kg = v[p++];
      c.mass_v_theta = v[p++];
      c.mass_r = v[p++];
      c.mass_z = v[p++];
    }
  }

 private:
  std::vector<MeasurementSystem> systems_;
  std::vector<SectorCells> grids_;
  std::vector<int> offset_;
  int total_cells_ = 0, intervals_ = 0;
  double interval_rad_ = 0, start_angle_rad_ = 0, origin_rad_ = 0;
  std::vector<CellSums> sums_, instant_, scratch_;
  std::vector<double> samples_;
  double reduction_s_ = 0;  // wall time of the reductions (not checkpointed)
  std::int64_t sample_count_ = 0;
};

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

// Turns the sums of system s into its report. omega_rad_s gives the duration
// of an interval (the strain of an interval is gamma_dot times it).
inline SystemResult analyse(const MeasurementRecorder& rec, int s, double omega_rad_s, const AttritionLaw& law) {
  SystemResult out;
  const MeasurementSystem& sys = rec.systems()[s];
  out.system = sys;
  const int n = sys.divisions, cells = n * n, ni = rec.intervals();
  out.intervals = ni;
  const std::size_t total = std::size_t(ni) * cells;
  for (auto* v : {&out.tau_D_Pa, &out.sqrt_J2_Pa, &out.v_theta_m_s, &out.strain_rate_1_s, &out.strain, &out.mass_fraction, &out.particles})
    v->assign(total, 0.0);
  out.empty.assign(total, 0);
  const double volume = sys.cell_volume_m3();
  const double c = std::cos(sys.centre_deg * M_PI / 180), sn = std::sin(sys.centre_deg * M_PI / 180);
  const double dt_interval = omega_rad_s > 0 ? rec.interval_rad() / omega_rad_s : 0;
  for (int k = 0; k < ni; ++k) {
    out.theta_imp_deg.push_back((k + 0.5) * rec.interval_rad() * 180 / M_PI);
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
      Mat3<double> sigma{};
      for (int q = 0; q < 9; ++q) sigma.m[q] = sum.stress_Nm[q] / (samples * volume);
      const Mat3<double> cyl = to_cylindrical(sigma, c, sn);
      out.tau_D_Pa[e] = tau_deviatoric_diagonal(cyl);
      out.sqrt_J2_Pa[e] = sqrt_j2(cyl);
      v_theta[cell] = sum.mass_v_theta / sum.mass_kg;
      r_mean[cell] = sum.mass_r / sum.mass_kg;
      z_mean[cell] = sum.mass_z / sum.mass_kg;
      mass[cell] = sum.mass_kg / samples;
      out.particles[e] = sum.count / samples;
      sector_mass += mass[cell];
    }
    const auto gamma = strain_rate(n, r_mean, z_mean, v_theta, filled).gamma_dot;
    for (int cell = 0; cell < cells; ++cell) {
      const std::size_t e = std::size_t(k) * cells + cell;
      out.v_theta_m_s[e] = v_theta[cell];
      out.strain_rate_1_s[e] = gamma[cell];
      out.strain[e] = gamma[cell] * dt_interval;
      out.mass_fraction[e] = sector_mass > 0 ? mass[cell] / sector_mass : 0;
    }
  }
  out.W_one_revolution_percent = attrition_one_revolution(law, cells, ni, out.mass_fraction, out.tau_D_Pa, out.strain);
  for (int o = 0; o < ni; ++o)
    out.W_by_origin_percent.push_back(attrition_one_revolution(law, cells, ni, out.mass_fraction, out.tau_D_Pa, out.strain, o));
  out.cell_tau_D_Pa.assign(cells, 0);
  out.cell_sqrt_J2_Pa.assign(cells, 0);
  out.cell_strain_per_rev.assign(cells, 0);
  out.cell_particles_mean.assign(cells, 0);
  // Means over the sampled intervals (all of them once a whole revolution is measured).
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
  return out;
}

}  // namespace mixstress
