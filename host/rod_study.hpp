#pragma once
// The rod mixer's parametric study (rod_mixer --study FILE): one factor at a
// time around a reference case. The study file (TOML) has
//   [reference]  flags of rod_mixer over its defaults (names without the
//                dashes, as in a scene file), shared by every case;
//   [factors]    flag = [values]: each value that differs from the
//                reference's is a case with that one flag changed.
// Each case is an ordinary run with its own files in the study's folder:
// a finished case is read back from its run file (/summary), an interrupted
// one resumed from its checkpoint, so the study can be stopped and started
// again at any point.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "errors.hpp"
#include "rod_run_summary.hpp"
#include "scene_config.hpp"
#include "text_file.hpp"

namespace mixstress {

struct RodStudyCase {
  std::string name;               // file stem in the study folder: "reference", "rpm_60"
  std::string factor;             // "" for the reference
  double value = 0;               // the factor's value (the reference: 0)
  std::vector<std::string> args;  // rod_mixer flags, "--key=value"
};

struct RodStudyPlan {
  std::vector<std::string> factors;               // in the file's order
  std::map<std::string, double> reference_value;  // per factor
  std::vector<RodStudyCase> cases;                // the reference first
};

// default_of(flag): the flag's default as text (its --help default); it
// throws for a name that is no flag.
inline RodStudyPlan read_rod_study(const std::string& path, const std::function<std::string(const std::string&)>& default_of) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("--study {}: {} (line {})", path, e.description(), e.source().begin.line));
  }
  std::map<std::string, std::string> ref;
  std::vector<std::string> ref_order;
  RodStudyPlan plan;
  std::vector<std::vector<double>> values;
  for (const auto& [section, node] : root) {
    const toml::table* t = node.as_table();
    const std::string sec(section.str());
    if (!t || (sec != "reference" && sec != "factors"))
      throw InputError(fmt::format("--study {}: '{}' is neither [reference] nor [factors]", path, sec));
    // toml++ iterates keys sorted; the cases follow the file's order.
    std::vector<std::pair<std::string, const toml::node*>> items;
    for (const auto& [key, v] : *t) items.emplace_back(std::string(key.str()), &v);
    std::stable_sort(items.begin(), items.end(),
                     [](const auto& a, const auto& b) { return a.second->source().begin.line < b.second->source().begin.line; });
    for (const auto& [k, node_ptr] : items) {
      const toml::node& v = *node_ptr;
      const std::string where = fmt::format("--study {}: {}.{}", path, sec, k);
      default_of(k);  // an unknown flag throws, naming it
      if (sec == "reference") {
        ref[k] = detail::toml_value_text(v, where);
        ref_order.push_back(k);
        continue;
      }
      const toml::array* a = v.as_array();
      if (!a || a->empty()) throw InputError(where + " must be a non-empty array of numbers, e.g. [15, 30, 60]");
      plan.factors.push_back(k);
      values.emplace_back();
      for (const auto& item : *a) {
        const auto x = item.value<double>();
        if (!x || item.is_boolean() || !std::isfinite(*x)) throw InputError(where + " must hold finite numbers only");
        if (std::count(values.back().begin(), values.back().end(), *x) > 0)
          throw InputError(fmt::format("{} holds {} twice (two cases would share one output)", where, *x));
        values.back().push_back(*x);
      }
    }
  }
  if (plan.factors.empty()) throw InputError(fmt::format("--study {}: no [factors]: nothing to vary", path));
  const auto args_of = [&](const std::string& factor, const std::string& value) {
    std::vector<std::string> a;
    for (const std::string& k : ref_order)
      if (k != factor) a.push_back(fmt::format("--{}={}", k, ref[k]));
    if (!factor.empty()) a.push_back(fmt::format("--{}={}", factor, value));
    return a;
  };
  plan.cases.push_back({"reference", "", 0, args_of("", "")});
  for (std::size_t f = 0; f < plan.factors.size(); ++f) {
    const std::string& k = plan.factors[f];
    const std::string ref_text = ref.count(k) ? ref[k] : default_of(k);
    double ref_value = 0;
    try {
      ref_value = std::stod(ref_text);
    } catch (const std::exception&) {
      throw InputError(fmt::format("--study {}: factor {} is not a number in the reference ({})", path, k, ref_text));
    }
    plan.reference_value[k] = ref_value;
    for (double x : values[f])
      if (x != ref_value) plan.cases.push_back({fmt::format("{}_{}", k, x), k, x, args_of(k, fmt::format("{}", x))});
  }
  return plan;
}

struct RodStudyRow {
  const RodStudyCase* c = nullptr;
  RodRunSummary s;
};

// The table of the headline numbers, one row per case (Markdown).
inline std::string rod_study_table(const std::vector<RodStudyRow>& rows) {
  std::string o =
      "| case | rods | bed top [mm] | mean [Pa] | p99 [Pa] | centre mean / p99 [Pa] | tail above [Pa] | Weibull k | Weibull scale [Pa] | KS p | torque [N m] | max at s/L | max at r, z [mm] | "
      "tail at base / front / outer [%] | wall [s] | wall per rev [s] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RodStudyRow& r : rows) {
    const RodRunSummary& s = r.s;
    o += fmt::format(
        "| {} | {} | {:.3g} | {:.4g} | {:.4g} | {:.4g} / {:.4g} | {:.4g} | {:.3g} | {:.4g} | {:.3g} | {:.4g} | {:.3f} | {:.3g}, {:.3g} | {:.0f} / {:.0f} / {:.0f} | {:.0f} | {:.0f} |\n",
        r.c->name, s.rods, s.settled_top_m * 1e3, s.mean_Pa, s.p99_Pa, s.centre_mean_Pa, s.centre_p99_Pa, s.weibull_threshold_Pa,
        s.weibull_shape, s.weibull_scale_Pa, s.weibull_ks_p, s.mean_torque_Nm, s.max_s_over_L, s.max_r_m * 1e3, s.max_z_m * 1e3,
        100 * s.base_high, 100 * s.front_high, 100 * s.outer_high, s.wall_s, s.wall_s_per_revolution);
  }
  return o;
}

inline std::string rod_study_csv(const std::vector<RodStudyRow>& rows) {
  std::string o = "case,factor,value";
  RodRunSummary names;
  for_each_summary_field(names, [&](const char* n, auto&) { o += std::string(",") + n; });
  o += "\n";
  for (const RodStudyRow& r : rows) {
    o += fmt::format("{},{},{}", r.c->name, r.c->factor, r.c->value);
    RodRunSummary s = r.s;
    for_each_summary_field(s, [&](const char*, auto& v) { o += fmt::format(",{}", v); });
    o += "\n";
  }
  return o;
}

}  // namespace mixstress
