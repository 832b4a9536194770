#pragma once
// Attrition of the bed (spec section 5): the modified Neil-Bridgwater shear-
// cell law W = K_N [(tau/tau_ref) Gamma^phi]^beta (W in percent by mass),
// applied cell by cell and interval by interval through one revolution, and
// extended to I revolutions as W_I = W_1 I^(phi beta).
#include <cmath>
#include <span>

namespace mixstress {

struct AttritionLaw {  // defaults: paracetamol
  double tau_ref_Pa = 0.183e6;
  double K_N = 0.71;
  double phi = 1.28;
  double beta = 0.49;
};

// The shear-cell law itself (percent by mass).
inline double shear_cell_attrition(const AttritionLaw& law, double tau_Pa, double strain) {
  return law.K_N * std::pow(tau_Pa / law.tau_ref_Pa * std::pow(strain, law.phi), law.beta);
}

// W for one revolution: K_N sum_c sum_n chi_cn (tau_cn/tau_ref)^beta
// [G_cn^(phi beta) - G_c(n-1)^(phi beta)], G_cn the strain of cell c summed
// over intervals 1..n. Arrays are interval-major: entry n * cells + c. The
// sum is cumulative in the strain (phi beta < 1 weights the first intervals
// more), so it depends on which interval is first: `origin` (0: the first
// array row) names it, and the rows are taken from there round the
// revolution.
inline double attrition_one_revolution(const AttritionLaw& law, int cells, int intervals, std::span<const double> mass_fraction,
                                       std::span<const double> tau_Pa, std::span<const double> strain, int origin = 0) {
  const double pb = law.phi * law.beta;
  double w = 0;
  for (int c = 0; c < cells; ++c) {
    double accumulated = 0, previous_power = 0;
    for (int n = 0; n < intervals; ++n) {
      const std::size_t e = std::size_t((n + origin) % intervals) * cells + c;
      accumulated += strain[e];
      const double power = std::pow(accumulated, pb);
      if (mass_fraction[e] > 0 && tau_Pa[e] > 0)
        w += mass_fraction[e] * std::pow(tau_Pa[e] / law.tau_ref_Pa, law.beta) * (power - previous_power);
      previous_power = power;
    }
  }
  return law.K_N * w;
}

// The other reading of the method's Eq. 6, term by term: a sum of per-interval
// powers K_N sum_c sum_n chi_cn (tau_cn/tau_ref)^beta Gamma_cn^(phi beta),
// Gamma_cn the strain of interval n alone. Independent of the origin, but
// it grows with the number of intervals (as N^(1 - phi beta) for a steady
// cell), where the cumulative form does not.
inline double attrition_interval_powers(const AttritionLaw& law, int cells, int intervals, std::span<const double> mass_fraction,
                                        std::span<const double> tau_Pa, std::span<const double> strain) {
  const double pb = law.phi * law.beta;
  double w = 0;
  for (int c = 0; c < cells; ++c)
    for (int n = 0; n < intervals; ++n) {
      const std::size_t e = std::size_t(n) * cells + c;
      if (mass_fraction[e] > 0 && tau_Pa[e] > 0)
        w += mass_fraction[e] * std::pow(tau_Pa[e] / law.tau_ref_Pa, law.beta) * std::pow(strain[e], pb);
    }
  return law.K_N * w;
}

// Cyclic steady state: attrition after I revolutions.
inline double attrition_after(const AttritionLaw& law, double w_one_revolution, double revolutions) {
  return w_one_revolution * std::pow(revolutions, law.phi * law.beta);
}

}  // namespace mixstress
