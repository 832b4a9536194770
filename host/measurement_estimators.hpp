#pragma once
// Every estimator beside the headline, from the same run's sums
// (docs/measurement.md, "estimators"): one row per choice that differs from
// the run's own in one slot (stress, strain velocity, stencil, attrition
// sum), and rows at the coarser intervals of 5 and 15 deg (and 1 deg when the
// run recorded 1 deg intervals) for both readings of the attrition sum; each
// with W_I=1, the largest cell tau_D and the strain per revolution of every
// system.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "measurement.hpp"

namespace mixstress {

struct EstimatorRow {
  std::string name;  // what differs from the headline ("headline" for the first row)
  EstimatorChoice choice;
  double interval_deg = 0;
  // Per system, in the recorder's order.
  std::vector<double> W_percent, cell_tau_D_max_Pa, cell_strain_per_rev_max, cell_strain_per_rev_mean;
};

namespace detail {

inline EstimatorRow estimator_row(std::string name, const MeasurementRecorder& rec, double omega_rad_s, const AttritionLaw& law,
                                  const EstimatorChoice& choice) {
  EstimatorRow row{std::move(name), choice, 360.0 / rec.intervals(), {}, {}, {}, {}};
  for (int s = 0; s < int(rec.systems().size()); ++s) {
    const SystemResult r = analyse(rec, s, omega_rad_s, law, choice);
    row.W_percent.push_back(r.W_one_revolution_percent);
    row.cell_tau_D_max_Pa.push_back(*std::max_element(r.cell_tau_D_Pa.begin(), r.cell_tau_D_Pa.end()));
    row.cell_strain_per_rev_max.push_back(*std::max_element(r.cell_strain_per_rev.begin(), r.cell_strain_per_rev.end()));
    double mean = 0;
    for (double g : r.cell_strain_per_rev) mean += g / double(r.cell_strain_per_rev.size());
    row.cell_strain_per_rev_mean.push_back(mean);
  }
  return row;
}

}  // namespace detail

inline std::vector<EstimatorRow> estimator_rows(const MeasurementRecorder& rec, double omega_rad_s, const AttritionLaw& law,
                                                const EstimatorChoice& headline) {
  std::vector<EstimatorRow> rows;
  if (rec.systems().empty()) return rows;
  rows.push_back(detail::estimator_row("headline", rec, omega_rad_s, law, headline));
  for (const auto& o : estimator_options())
    for (int k = 0; k < o.count(); ++k) {
      if (k == o.get(headline)) continue;
      EstimatorChoice c = headline;
      o.set(c, k);
      rows.push_back(detail::estimator_row(fmt::format("{} {}", o.key, o.names[k]), rec, omega_rad_s, law, c));
    }
  EstimatorChoice other_sum = headline;
  other_sum.sum = headline.sum == AttritionSum::cumulative ? AttritionSum::interval_powers : AttritionSum::cumulative;
  const double interval_deg = 360.0 / rec.intervals();
  for (double deg : {1.0, 5.0, 15.0}) {
    const double f = deg / interval_deg;
    const int factor = static_cast<int>(std::lround(f));
    if (factor < 2 || std::abs(f - factor) > 1e-9 || rec.intervals() % factor != 0) continue;
    const MeasurementRecorder coarse = rec.coarsened(factor);
    rows.push_back(detail::estimator_row(fmt::format("interval {:g} deg", deg), coarse, omega_rad_s, law, headline));
    rows.push_back(detail::estimator_row(fmt::format("interval {:g} deg, attrition_sum {}", deg, estimator_options()[3].value(other_sum)),
                                         coarse, omega_rad_s, law, other_sum));
  }
  return rows;
}

}  // namespace mixstress
