#pragma once
// The tables of a run's rod stresses (host/rod_stress_sampler.hpp): the
// loads, moments and stress against s/L (means over rods and samples), the
// stress against phi at the centre-plane, and the distribution of each
// rod-sample's largest maximum absolute principal stress with the Weibull
// fit of its upper tail (host/weibull_fit.hpp). The headline numbers are a
// struct too, for a study's table.
#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "rod_stress_sampler.hpp"
#include "weibull_fit.hpp"

namespace mixstress {

struct RodStressSummary {
  std::int64_t rod_samples = 0;
  double mean_Pa = 0, p99_Pa = 0, max_Pa = 0;    // of the rod-samples' largest stress
  double centre_mean_Pa = 0, centre_p99_Pa = 0;  // of the largest stress at the centre-plane section
  double centre_peak_fraction = 0;               // rod-samples whose largest stress is at the centre-plane section
  WeibullTailFit weibull;
};

inline RodStressSummary summarize_rod_stresses(const RodStressSampler& s, double tail_quantile, int bootstrap = 200) {
  RodStressSummary out;
  out.rod_samples = s.rod_samples;
  if (s.peaks.empty()) return out;
  std::vector<double> peak, centre;
  const int mid = s.settings().sections / 2;
  std::int64_t at_centre = 0;
  for (const RodStressPeak& p : s.peaks) {
    peak.push_back(p.stress_Pa);
    centre.push_back(p.centre_stress_Pa);
    at_centre += p.section == mid;
    out.mean_Pa += p.stress_Pa;
    out.centre_mean_Pa += p.centre_stress_Pa;
  }
  const double n = double(peak.size());
  out.mean_Pa /= n;
  out.centre_mean_Pa /= n;
  out.p99_Pa = sample_quantile(peak, 0.99);
  out.centre_p99_Pa = sample_quantile(centre, 0.99);
  out.max_Pa = *std::max_element(peak.begin(), peak.end());
  out.centre_peak_fraction = double(at_centre) / n;
  out.weibull = fit_weibull_tail(peak, sample_quantile(peak, tail_quantile), bootstrap);
  return out;
}

// The report as text (stdout and the run file's attribute).
inline std::string rod_stress_report(const RodStressSampler& s, const RodStressSummary& sum, double tail_quantile) {
  const int ns = s.settings().sections, nphi = s.settings().angles, mid = ns / 2;
  std::string t = fmt::format("rod stresses: {} samples, {} rod-samples, {} sections x {} angles\n", s.samples, s.rod_samples, ns, nphi);
  t += "  s/L      N [N]     |V| [N]   |T| [N m]   |M_b| [N m]   stress mean [Pa] (over phi)   max over phi [Pa]\n";
  for (int j = 0; j < ns; ++j) {
    double over_phi = 0, top = 0;
    for (int k = 0; k < nphi; ++k) {
      const double v = s.mean(s.stress_sum_Pa, std::size_t(j) * std::size_t(nphi) + std::size_t(k));
      over_phi += v / nphi;
      top = std::max(top, v);
    }
    t += fmt::format("  {:+.3f}  {:+.3e}  {:.3e}  {:.3e}  {:.3e}  {:.4e}  {:.4e}\n", s.mean(s.s_over_length_sum, std::size_t(j)),
                     s.mean(s.axial_sum_N, std::size_t(j)), s.mean(s.shear_sum_N, std::size_t(j)), s.mean(s.twist_sum_Nm, std::size_t(j)),
                     s.mean(s.bending_sum_Nm, std::size_t(j)), over_phi, top);
  }
  t += "  at the centre-plane against phi (0: facing up):\n  phi [deg]  stress mean [Pa]\n";
  for (int k = 0; k < nphi; ++k)
    t += fmt::format("  {:8.1f}  {:.4e}\n", 360.0 * k / nphi,
                     s.mean(s.stress_sum_Pa, std::size_t(mid) * std::size_t(nphi) + std::size_t(k)));
  t += fmt::format(
      "  largest stress per rod-sample: mean {:.4e} Pa, 99th percentile {:.4e} Pa, largest {:.4e} Pa; at the centre-plane "
      "section in {:.1f} % of rod-samples\n",
      sum.mean_Pa, sum.p99_Pa, sum.max_Pa, 100 * sum.centre_peak_fraction);
  t += fmt::format("  at the centre-plane: mean {:.4e} Pa, 99th percentile {:.4e} Pa\n", sum.centre_mean_Pa, sum.centre_p99_Pa);
  const WeibullTailFit& w = sum.weibull;
  t += fmt::format(
      "  Weibull fit of the tail above the {:.3g} quantile ({:.4e} Pa, {} of {} samples): shape k = {:.4g}, scale = {:.4e} Pa; "
      "KS D = {:.4f} (bootstrap p = {:.3f}), AD A^2 = {:.3f}\n",
      tail_quantile, w.threshold, w.tail, w.total, w.shape_k, w.scale, w.ks_distance, w.ks_p_value, w.anderson_darling);
  return t;
}

}  // namespace mixstress
