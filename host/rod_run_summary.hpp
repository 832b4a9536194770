#pragma once
// The headline numbers of a rod mixer run, as the run file's /summary group
// holds them: what the parametric study (host/rod_study.hpp) tabulates per
// case, read back from each finished case's file.
#include <algorithm>
#include <cstdint>
#include <string>

#include "hdf5_file.hpp"
#include "rod_mixer.hpp"
#include "rod_mixer_run.hpp"
#include "rod_stress_report.hpp"

namespace mixstress {

struct RodRunSummary {
  std::int64_t rods = 0, rod_samples = 0;
  double mean_Pa = 0, p99_Pa = 0, max_Pa = 0;    // of the rod-samples' largest stress
  double centre_mean_Pa = 0, centre_p99_Pa = 0;  // of the largest stress at the centre-plane section
  double settled_top_m = 0;                      // the settled bed's highest rod centre
  double weibull_threshold_Pa = 0, weibull_shape = 0, weibull_scale_Pa = 0, weibull_ks_p = 0;
  double mean_torque_Nm = 0;
  // Where the largest rod-sample is: along the rod and in the vessel.
  double max_s_over_L = 0, max_r_m = 0, max_z_m = 0, max_ahead_deg = 0;
  double centre_peak_fraction = 0;                       // rod-samples whose largest stress is at the centre-plane
  double base_high = 0, front_high = 0, outer_high = 0;  // StressPlaces of the tail
  double measured_revolutions = 0, wall_s = 0, wall_s_per_revolution = 0;
  double sampling_share = 0;  // of the measured phase's wall time, the extra of the sampled steps
};

inline RodRunSummary rod_run_summary(const RodMixerConfig& c, std::size_t rods, const RodMixerRunState& st, const RodStressSummary& sum,
                                     const StressPlaces& pl) {
  RodRunSummary s;
  s.rods = std::int64_t(rods);
  s.rod_samples = sum.rod_samples;
  s.mean_Pa = sum.mean_Pa, s.p99_Pa = sum.p99_Pa, s.max_Pa = sum.max_Pa;
  s.centre_mean_Pa = sum.centre_mean_Pa, s.centre_p99_Pa = sum.centre_p99_Pa;
  s.settled_top_m = st.settled_top_m;
  s.weibull_threshold_Pa = sum.weibull.threshold, s.weibull_shape = sum.weibull.shape_k, s.weibull_scale_Pa = sum.weibull.scale,
  s.weibull_ks_p = sum.weibull.ks_p_value;
  s.mean_torque_Nm = st.torque_sum_Nm / double(std::max<std::int64_t>(st.measured_steps, 1));
  const auto& peaks = st.sampler.peaks;
  if (!peaks.empty()) {
    const std::size_t k =
        std::size_t(std::max_element(peaks.begin(), peaks.end(), [](const auto& a, const auto& b) { return a.stress_Pa < b.stress_Pa; }) -
                    peaks.begin());
    s.max_s_over_L = peaks[k].s_over_length, s.max_r_m = st.places[k].r_m, s.max_z_m = st.places[k].z_m;
    s.max_ahead_deg = st.places[k].ahead_rad * 180 / M_PI;
  }
  s.centre_peak_fraction = sum.centre_peak_fraction;
  s.base_high = pl.base_high, s.front_high = pl.front_high, s.outer_high = pl.outer_high;
  s.measured_revolutions = c.measured_revolutions;
  s.wall_s = st.wall_s;
  s.wall_s_per_revolution = st.measured_wall_s / std::max(1e-12, c.measured_revolutions);
  // The sampled steps less what as many plain steps take.
  const double steps = double(st.measured_steps), sampled = double(st.sampler.samples);
  if (steps > sampled && st.measured_wall_s > 0) {
    const double plain = (st.measured_wall_s - st.sampled_steps_wall_s) / (steps - sampled);
    s.sampling_share = (st.sampled_steps_wall_s - sampled * plain) / st.measured_wall_s;
  }
  return s;
}

// Every field by name: one list for the writer and the reader.
template <class F>
void for_each_summary_field(RodRunSummary& s, F&& f) {
  f("rods", s.rods);
  f("rod_samples", s.rod_samples);
  f("mean_stress_Pa", s.mean_Pa);
  f("p99_stress_Pa", s.p99_Pa);
  f("max_stress_Pa", s.max_Pa);
  f("centre_mean_stress_Pa", s.centre_mean_Pa);
  f("centre_p99_stress_Pa", s.centre_p99_Pa);
  f("settled_top_m", s.settled_top_m);
  f("weibull_threshold_Pa", s.weibull_threshold_Pa);
  f("weibull_shape", s.weibull_shape);
  f("weibull_scale_Pa", s.weibull_scale_Pa);
  f("weibull_ks_p_value", s.weibull_ks_p);
  f("mean_torque_Nm", s.mean_torque_Nm);
  f("max_s_over_L", s.max_s_over_L);
  f("max_r_m", s.max_r_m);
  f("max_z_m", s.max_z_m);
  f("max_ahead_of_blade_deg", s.max_ahead_deg);
  f("centre_peak_fraction", s.centre_peak_fraction);
  f("tail_base_fraction", s.base_high);
  f("tail_front_fraction", s.front_high);
  f("tail_outer_fraction", s.outer_high);
  f("measured_revolutions", s.measured_revolutions);
  f("wall_s", s.wall_s);
  f("wall_s_per_revolution", s.wall_s_per_revolution);
  f("sampling_share", s.sampling_share);
}

inline void write_rod_run_summary(h5::File& f, RodRunSummary s) {
  f.group("/summary");
  for_each_summary_field(s, [&](const char* name, auto& v) { f.write_scalar(std::string("/summary/") + name, v); });
}

inline RodRunSummary read_rod_run_summary(const h5::File& f) {
  RodRunSummary s;
  for_each_summary_field(s,
                         [&](const char* name, auto& v) { v = f.read_scalar<std::decay_t<decltype(v)>>(std::string("/summary/") + name); });
  return s;
}

}  // namespace mixstress
