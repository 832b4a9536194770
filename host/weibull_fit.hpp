#pragma once
// A two-parameter Weibull distribution fitted to the upper tail of a sample
// (the rods' largest maximum absolute principal stresses,
// ../shared/spec/rod-stresses.md): the samples above a threshold t are
// taken as drawn from a Weibull F(x) = 1 - exp(-(x/lambda)^k) truncated
// below at t, and (k, lambda) maximise that likelihood,
//   l = sum_i [ln k - k ln lambda + (k - 1) ln x_i - (x_i^k - t^k) / lambda^k].
// For a given k the best lambda^k is sum (x_i^k - t^k) / n, so l is
// maximised over k alone (the root of its slope).
// t = 0 is the ordinary Weibull fit. Goodness of fit: the Kolmogorov-Smirnov
// distance D and the Anderson-Darling A^2 of the tail against the fitted
// truncated law, with a parametric-bootstrap p-value for D (samples of the
// fitted law refitted: the tabulated KS p-values do not hold for fitted
// parameters). The Weibull probability plot's points and line.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "errors.hpp"
#include "random.hpp"

namespace mixstress {

struct WeibullTailFit {
  double threshold = 0;    // t, the samples' unit
  std::int64_t tail = 0;   // samples above t
  std::int64_t total = 0;  // samples in all
  double shape_k = 0, scale = 0;
  double ks_distance = 0, anderson_darling = 0;
  double ks_p_value = -1;  // bootstrap; -1 if not computed
};

// The shape's search range: a fit at either end found no root (the tail is
// no Weibull tail there), and says so where it is reported.
inline constexpr double kWeibullShapeMin = 0.05, kWeibullShapeMax = 500;
inline bool weibull_at_bound(double k) { return !(k > kWeibullShapeMin * (1 + 1e-9) && k < kWeibullShapeMax * (1 - 1e-9)); }

namespace detail {
// The profile likelihood's slope dl/dk / n = 1/k + mean(ln y) - S'/S and
// its derivative, S(k) = sum (y^k - tau^k) over the tail y scaled so that
// max y = 1 (tau = t / c), S' and S'' its k-derivatives.
struct WeibullSlope {
  double g, dg, s;
};
inline WeibullSlope weibull_slope(const std::vector<double>& log_y, double log_tau, double mean_log_y, double k) {
  double s = 0, s1 = 0, s2 = 0;
  for (double l : log_y) {
    const double p = std::exp(k * l);
    s += p, s1 += p * l, s2 += p * l * l;
  }
  if (std::isfinite(log_tau)) {
    const double n = double(log_y.size()), p = std::exp(k * log_tau);
    s -= n * p, s1 -= n * p * log_tau, s2 -= n * p * log_tau * log_tau;
  }
  return {1 / k + mean_log_y - s1 / s, -1 / (k * k) - (s2 * s - s1 * s1) / (s * s), s};
}

// (k, lambda) of the tail x (all > t, not empty): the root of the slope in
// k in [kWeibullShapeMin, kWeibullShapeMax] (the first sign change of a scan of ln k, then Newton
// kept inside that bracket, bisecting where a step leaves it).
inline void weibull_mle(const std::vector<double>& x, double t, double& k_out, double& scale_out) {
  const double c = *std::max_element(x.begin(), x.end());
  const double log_tau = t > 0 ? std::log(t / c) : -std::numeric_limits<double>::infinity();
  std::vector<double> log_y(x.size());
  double mean = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mean += (log_y[i] = std::log(x[i] / c));
  mean /= double(x.size());
  const auto slope = [&](double k) { return weibull_slope(log_y, log_tau, mean, k); };
  double lo = kWeibullShapeMin, hi = kWeibullShapeMax;
  for (int g = 1; g <= 24; ++g) {
    const double k = lo * std::pow(hi / lo, g / 24.0);
    if (slope(k).g < 0) {
      hi = k;
      lo = g > 1 ? kWeibullShapeMin * std::pow(kWeibullShapeMax / kWeibullShapeMin, (g - 1) / 24.0) : lo;
      break;
    }
  }
  double k = std::sqrt(lo * hi);
  for (int it = 0; it < 100 && hi - lo > 1e-13 * k; ++it) {
    const WeibullSlope w = slope(k);
    if (w.g > 0) lo = k;
    else hi = k;
    const double next = k - w.g / w.dg;
    if (next > lo && next < hi && std::abs(next - k) < 1e-13 * k) {
      k = next;
      break;
    }
    k = next > lo && next < hi ? next : 0.5 * (lo + hi);
  }
  const double s = slope(k).s;
  k_out = k;
  scale_out = c * std::pow(s / double(x.size()), 1 / k);
}

// The truncated law's CDF at x >= t.
inline double truncated_weibull_cdf(double x, double t, double k, double scale) {
  return -std::expm1(-(std::pow(x / scale, k) - std::pow(t / scale, k)));
}

// KS D and AD A^2 of the sorted tail against the fitted law.
inline void weibull_fit_statistics(const std::vector<double>& sorted, double t, double k, double scale, double& d, double& a2) {
  const double n = double(sorted.size());
  d = 0;
  double s = 0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double f = std::clamp(truncated_weibull_cdf(sorted[i], t, k, scale), 1e-300, 1 - 1e-16);
    d = std::max({d, (double(i) + 1) / n - f, f - double(i) / n});
    const double f_rev = std::clamp(truncated_weibull_cdf(sorted[sorted.size() - 1 - i], t, k, scale), 1e-300, 1 - 1e-16);
    s += (2 * double(i) + 1) * (std::log(f) + std::log1p(-f_rev));
  }
  a2 = -n - s / n;
}
}  // namespace detail

// The value below which a fraction q of the samples lie (linear between
// order statistics).
inline double sample_quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double at = q * double(v.size() - 1);
  const std::size_t i = std::size_t(std::floor(at));
  return i + 1 < v.size() ? v[i] + (at - double(i)) * (v[i + 1] - v[i]) : v.back();
}

// Fits the samples above `threshold` (>= 0). bootstrap: refits for the
// p-value of D (0: none), from a fixed seed (the same p on every run).
inline WeibullTailFit fit_weibull_tail(const std::vector<double>& samples, double threshold, int bootstrap = 200) {
  if (!(threshold >= 0) || !std::isfinite(threshold))
    throw InputError(fmt::format("Weibull tail threshold {} must be >= 0 and finite", threshold));
  WeibullTailFit fit;
  fit.threshold = threshold;
  fit.total = std::int64_t(samples.size());
  std::vector<double> tail;
  for (double x : samples)
    if (x > threshold && std::isfinite(x)) tail.push_back(x);
  fit.tail = std::int64_t(tail.size());
  if (tail.size() < 10) return fit;  // too few to fit: k = lambda = 0
  std::sort(tail.begin(), tail.end());
  detail::weibull_mle(tail, threshold, fit.shape_k, fit.scale);
  detail::weibull_fit_statistics(tail, threshold, fit.shape_k, fit.scale, fit.ks_distance, fit.anderson_darling);
  if (bootstrap <= 0) return fit;
  SplitMix64 rng(0x5eed);
  int larger = 0;
  std::vector<double> draw(tail.size());
  const double tk = std::pow(threshold / fit.scale, fit.shape_k);
  for (int b = 0; b < bootstrap; ++b) {
    for (double& x : draw) x = fit.scale * std::pow(tk - std::log1p(-rng.uniform()), 1 / fit.shape_k);
    std::sort(draw.begin(), draw.end());
    double k = 0, scale = 0, d = 0, a2 = 0;
    detail::weibull_mle(draw, threshold, k, scale);
    detail::weibull_fit_statistics(draw, threshold, k, scale, d, a2);
    larger += d >= fit.ks_distance;
  }
  fit.ks_p_value = (larger + 1.0) / (bootstrap + 1.0);
  return fit;
}

// The Weibull probability plot of the tail: per tail sample (ascending),
// ln x and ln(-ln(1 - F)) with F the tail's empirical CDF at it
// ((rank - 1/2) / n); the fitted truncated law is the curve
// ln((x/lambda)^k - (t/lambda)^k) (weibull_plot_curve), a line of slope k
// when t = 0.
struct WeibullPlotPoint {
  double ln_x, ln_ln;
};
inline std::vector<WeibullPlotPoint> weibull_plot_points(const std::vector<double>& samples, double threshold) {
  std::vector<double> tail;
  for (double x : samples)
    if (x > threshold && x > 0 && std::isfinite(x)) tail.push_back(x);
  std::sort(tail.begin(), tail.end());
  std::vector<WeibullPlotPoint> out;
  const double n = double(tail.size());
  for (std::size_t i = 0; i < tail.size(); ++i) out.push_back({std::log(tail[i]), std::log(-std::log1p(-(double(i) + 0.5) / n))});
  return out;
}
inline double weibull_plot_curve(const WeibullTailFit& f, double x) {
  return std::log(std::pow(x / f.scale, f.shape_k) - std::pow(f.threshold / f.scale, f.shape_k));
}

}  // namespace mixstress
