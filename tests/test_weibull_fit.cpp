// The Weibull fit of a sample's upper tail (host/weibull_fit.hpp): known
// parameters recovered from synthetic samples, whole and truncated at a
// quantile (within 4 of the estimator's standard errors, measured by
// repeating the fit); the bootstrap p-value of the Kolmogorov-Smirnov
// distance keeps a sample of the law and rejects one of another law; the
// probability plot of a Weibull sample's tail is the fitted curve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "host/random.hpp"
#include "host/weibull_fit.hpp"

namespace mixstress {
namespace {

std::vector<double> weibull_sample(SplitMix64& rng, std::size_t n, double k, double scale) {
  std::vector<double> v(n);
  for (double& x : v) x = scale * std::pow(-std::log1p(-rng.uniform()), 1 / k);
  return v;
}

// 40 fits of 20,000 samples with k = 2.5, lambda = 1e5 (Pa), whole and
// above the 80th percentile (4,000 each): the mean estimate within 4
// standard errors of the mean, the spread of a single fit as the asymptotic
// one (the whole fit's k: 0.78 k / sqrt(n)) within 30 %.
TEST(WeibullFit, RecoversKnownParameters) {
  SplitMix64 rng(3);
  const double k = 2.5, scale = 1e5;
  for (double q : {0.0, 0.8}) {
    double sk = 0, sk2 = 0, sl = 0, sl2 = 0;
    const int fits = 40;
    std::int64_t tail = 0;
    for (int f = 0; f < fits; ++f) {
      const std::vector<double> x = weibull_sample(rng, 20000, k, scale);
      const WeibullTailFit w = fit_weibull_tail(x, q > 0 ? sample_quantile(x, q) : 0.0, 0);
      sk += w.shape_k, sk2 += w.shape_k * w.shape_k, sl += w.scale, sl2 += w.scale * w.scale;
      tail = w.tail;
    }
    const double mk = sk / fits, mk_sd = std::sqrt(sk2 / fits - mk * mk), ml = sl / fits, ml_sd = std::sqrt(sl2 / fits - ml * ml);
    std::printf("tail above q = %.1f (%lld samples): k %.4f +- %.4f, lambda %.1f +- %.1f\n", q, (long long)tail, mk, mk_sd, ml, ml_sd);
    EXPECT_NEAR(mk, k, 4 * mk_sd / std::sqrt(double(fits)));
    EXPECT_NEAR(ml, scale, 4 * ml_sd / std::sqrt(double(fits)));
    if (q == 0) {
      EXPECT_NEAR(mk_sd, 0.78 * k / std::sqrt(20000.0), 0.3 * 0.78 * k / std::sqrt(20000.0));
    }
    EXPECT_LT(mk_sd, 0.05 * k);
  }
}

// The bootstrap p of D: a Weibull sample's tail is not rejected (p > 0.05),
// a lognormal sample's tail (sigma 0.5) is (p = 1/101, the least), and its AD A^2 is
// far above the Weibull sample's.
TEST(WeibullFit, GoodnessOfFitTellsTheLawApart) {
  SplitMix64 rng(9);
  const std::vector<double> good = weibull_sample(rng, 20000, 3.0, 2e5);
  std::vector<double> bad(20000);
  for (double& x : bad) x = 1e5 * std::exp(0.5 * rng.normal());
  const WeibullTailFit g = fit_weibull_tail(good, sample_quantile(good, 0.5), 100);
  const WeibullTailFit b = fit_weibull_tail(bad, sample_quantile(bad, 0.5), 100);
  std::printf("Weibull: k %.3f, D %.4f, A2 %.3f, p %.3f; lognormal: k %.3f, D %.4f, A2 %.3f, p %.3f\n", g.shape_k, g.ks_distance,
              g.anderson_darling, g.ks_p_value, b.shape_k, b.ks_distance, b.anderson_darling, b.ks_p_value);
  EXPECT_GT(g.ks_p_value, 0.05);
  EXPECT_LE(b.ks_p_value, 1.0 / 101);  // no refitted sample of the fitted law as far off
  EXPECT_GT(b.anderson_darling, 5 * g.anderson_darling);
}

// The plot of a Weibull sample's tail above its 70th percentile: the
// points lie on the fitted truncated law's curve (within 0.05 over the
// central 80 %), and a bad threshold is refused by name.
TEST(WeibullFit, ProbabilityPlotIsTheFittedCurve) {
  SplitMix64 rng(4);
  const std::vector<double> x = weibull_sample(rng, 50000, 2.0, 3e5);
  const double t = sample_quantile(x, 0.7);
  const WeibullTailFit w = fit_weibull_tail(x, t, 0);
  const std::vector<WeibullPlotPoint> pts = weibull_plot_points(x, t);
  ASSERT_EQ(std::int64_t(pts.size()), w.tail);
  double worst = 0;
  for (std::size_t i = pts.size() / 10; i < pts.size() * 9 / 10; ++i)
    worst = std::max(worst, std::abs(pts[i].ln_ln - weibull_plot_curve(w, std::exp(pts[i].ln_x))));
  std::printf("plot: %zu points, k %.4f, lambda %.1f, largest distance from the curve %.4f\n", pts.size(), w.shape_k, w.scale, worst);
  EXPECT_LT(worst, 0.05);
  try {
    fit_weibull_tail(x, -1.0);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("threshold -1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mixstress
