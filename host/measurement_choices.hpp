#pragma once
// The modelling choices the method leaves open (docs/measurement.md,
// "estimators"): how a cell's stress is estimated from the contact forces,
// where a cell's mean velocity is placed and how it is differenced, and how
// Eq. 6's attrition sum is read. A run reports its chosen one as the headline
// and every other one beside it, from the same sums.
#include <fmt/format.h>

#include <array>
#include <string>

#include "errors.hpp"
#include "strain_rate.hpp"

namespace mixstress {

enum class StressEstimator { full, normal_only, per_face };
enum class StrainVelocity { mass_centre, cell_centre };
enum class AttritionSum { cumulative, interval_powers };

struct EstimatorChoice {
  StressEstimator stress = StressEstimator::full;
  StrainVelocity velocity = StrainVelocity::mass_centre;
  StrainStencil stencil = StrainStencil::parabola;
  AttritionSum sum = AttritionSum::cumulative;
  bool operator==(const EstimatorChoice&) const = default;
};

// One slot of the choice as a named option (scene file key and flag): the
// names are its values in enum order.
struct EstimatorOption {
  const char* key;   // [measurement] key
  const char* flag;  // command line
  const char* help;
  std::array<const char*, 3> names;  // "" past the last
  int (*get)(const EstimatorChoice&);
  void (*set)(EstimatorChoice&, int);

  int count() const { return names[2][0] ? 3 : 2; }
  std::string choices() const {
    std::string s;
    for (int k = 0; k < count(); ++k) s += fmt::format("{}\"{}\"", k ? (k + 1 == count() ? " or " : ", ") : "", names[k]);
    return s;
  }
  // Sets the slot by name; an unknown name is an error naming where it came from.
  void apply(EstimatorChoice& c, const std::string& name, const std::string& where) const {
    for (int k = 0; k < count(); ++k)
      if (name == names[k]) return set(c, k);
    throw InputError(fmt::format("{}: \"{}\" must be {}", where, name, choices()));
  }
  std::string value(const EstimatorChoice& c) const { return names[get(c)]; }
};

inline const std::array<EstimatorOption, 4>& estimator_options() {
  static const std::array<EstimatorOption, 4> options{{
      {"stress_estimator",
       "--stress-estimator",
       "cell stress from the contacts: full (Love-Weber f (x) l), normal-only (f_n (x) l), per-face (the method's sigma_ii)",
       {"full", "normal-only", "per-face"},
       [](const EstimatorChoice& c) { return int(c.stress); },
       [](EstimatorChoice& c, int k) { c.stress = StressEstimator(k); }},
      {"strain_velocity",
       "--strain-velocity",
       "where a cell's mean velocity is placed: mass-centre or cell-centre",
       {"mass-centre", "cell-centre", ""},
       [](const EstimatorChoice& c) { return int(c.velocity); },
       [](EstimatorChoice& c, int k) { c.velocity = StrainVelocity(k); }},
      {"strain_stencil",
       "--strain-stencil",
       "velocity derivative: parabola (three cells) or two-point",
       {"parabola", "two-point", ""},
       [](const EstimatorChoice& c) { return int(c.stencil); },
       [](EstimatorChoice& c, int k) { c.stencil = StrainStencil(k); }},
      {"attrition_sum",
       "--attrition-sum",
       "Eq. 6 read as increments of the cumulative strain's power (cumulative) or per-interval powers (interval-powers)",
       {"cumulative", "interval-powers", ""},
       [](const EstimatorChoice& c) { return int(c.sum); },
       [](EstimatorChoice& c, int k) { c.sum = AttritionSum(k); }},
  }};
  return options;
}

// The option of a scene-file key "measurement.<key>", or null.
inline const EstimatorOption* estimator_option_of(const std::string& section_key) {
  for (const auto& o : estimator_options())
    if (section_key == std::string("measurement.") + o.key) return &o;
  return nullptr;
}

// "full, mass-centre, parabola, cumulative"
inline std::string estimator_name(const EstimatorChoice& c) {
  std::string s;
  for (const auto& o : estimator_options()) s += (s.empty() ? "" : ", ") + o.value(c);
  return s;
}

}  // namespace mixstress
