#pragma once
// Measurement systems of the agitated bed (spec sections 4-6) and their
// recorder: every system's cells are summed in one pass over the particles at
// each sampling instant (kernels/measurement_cells.hpp); the sums are kept
// per interval of impeller rotation (default 5 deg), phase-averaged over the
// measured revolutions (host/measurement.hpp turns them into results).
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "attrition.hpp"
#include "measurement_choices.hpp"
#include "errors.hpp"
#include "kernels/measurement_cells.hpp"
#include "openmp/cell_sums.hpp"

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
  EstimatorChoice estimator;  // the headline's; every other one is reported beside it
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

  // One sampling instant (the particles with their contact stress sums of the step).
  template <class T>
  void sample(double impeller_angle_rad, const CellInputs<T>& particles) {
    const auto t0 = std::chrono::steady_clock::now();
    sum_cells<T>(grids_, offset_, particles, scratch_, instant_);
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
    for (CellSums c : sums_) c.for_each_value([&](double x) { v.push_back(x); });
    return v;
  }
  void restore(const std::vector<double>& v) {
    const std::size_t need = 1 + samples_.size() + sums_.size() * CellSums::kValues;
    if (v.size() != need) throw RunError(fmt::format("checkpoint: measurement state has {} values, expected {}", v.size(), need));
    std::size_t p = 0;
    start_angle_rad_ = v[p++];
    for (auto& s : samples_) s = v[p++];
    for (auto& c : sums_) c.for_each_value([&](double& x) { x = v[p++]; });
  }

  // The same sums in intervals `factor` times as long (factor divides the
  // interval count): interval K holds this one's K factor .. (K + 1) factor - 1,
  // added in order.
  MeasurementRecorder coarsened(int factor) const {
    MeasurementRecorder out(systems_, 360.0 / (intervals_ / factor));
    out.start_angle_rad_ = start_angle_rad_;
    for (int k = 0; k < intervals_; ++k) {
      const int K = k / factor;
      out.samples_[K] += samples_[k];
      for (int c = 0; c < total_cells_; ++c) out.sums_[std::size_t(K) * total_cells_ + c] += sums_[std::size_t(k) * total_cells_ + c];
    }
    return out;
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

}  // namespace mixstress
