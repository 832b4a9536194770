#pragma once
// Reading the agitated-bed scene file (TOML): every key must be a known
// parameter (bed_config.hpp) or one of the string keys; numbers are checked
// against their ranges. Errors name the file, the key and the limit.
#include <toml++/toml.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "bed_config.hpp"

namespace mixstress {

// The keys that choose between two strings: their field (nullptr for any
// other key) and their two values (the default first).
inline std::string* string_choice(const std::string& name, BedConfig& c) {
  if (name == "contact.model") return &c.contacts.model;
  if (name == "contact.tangential") return &c.contacts.tangential;
  if (name == "run.precision") return &c.precision;
  if (name == "run.vessel") return &c.vessel;
  return nullptr;
}
inline std::pair<std::string, std::string> string_choices(const std::string& name) {
  if (name == "contact.model") return {"linear", kHertzMindlinModel};
  if (name == "contact.tangential") return {"history", kSlipTangential};
  if (name == "run.precision") return {"double", "float"};
  return {"whole", "half"};
}

// The sections of a scene (a scene file's, or a study variant's); `path`
// is what the messages name it by.
inline void apply_scene_table(const toml::table& root, const std::string& path, BedConfig& cfg) {
  std::vector<const BedParam*> model_keys;  // given keys of one contact model only
  for (const auto& [section, node] : root) {
    const toml::table* t = node.as_table();
    if (!t) throw InputError(fmt::format("{}: top-level key '{}' must be a [section]", path, section.str()));
    for (const auto& [key, value] : *t) {
      const std::string name = std::string(section.str()) + "." + std::string(key.str());
      if (std::string* choice = string_choice(name, cfg)) {
        const auto [a, b] = string_choices(name);
        const auto s = value.value<std::string>();
        if (!s || (*s != a && *s != b))
          throw InputError(fmt::format("{}: {} = {} must be \"{}\" or \"{}\"", path, name,
                                       s ? "\"" + *s + "\"" : std::string("a value that is not a string"), a, b));
        *choice = *s;
        continue;
      }
      if (const EstimatorOption* o = estimator_option_of(name)) {
        const auto s = value.value<std::string>();
        if (!s) throw InputError(fmt::format("{}: {} must be a string, {}", path, name, o->choices()));
        o->apply(cfg.measurement.estimator, *s, path + ": " + name);
        continue;
      }
      if (name == "impeller.blade" || name == "output.path" || name == "output.settled_dir") {
        const auto s = value.value<std::string>();
        if (!s) throw InputError(fmt::format("{}: {} must be a string", path, name));
        if (s->empty()) throw InputError(fmt::format("{}: {} = \"\" is not a path", path, name));
        if (name == "impeller.blade") {
          if (*s != "retreat" && *s != "flat")
            throw InputError(fmt::format("{}: impeller.blade = \"{}\" must be \"retreat\" or \"flat\"", path, *s));
          cfg.blade = *s;
        } else if (name == "output.path") {
          cfg.output = *s;
        } else {
          cfg.settled_dir = *s;
        }
        continue;
      }
      if (name == "measurement.sectors_deg" || name == "measurement.divisions") {
        const toml::array* a = value.as_array();
        if (!a) throw InputError(fmt::format("{}: {} must be an array of numbers, e.g. [10, 25, 40]", path, name));
        std::vector<double>& list = name == "measurement.sectors_deg" ? cfg.measurement.sectors_deg : cfg.measurement.divisions;
        list.clear();
        for (const auto& item : *a) {
          const auto v = item.value<double>();
          if (!v || item.is_boolean()) throw InputError(fmt::format("{}: {} must hold numbers only", path, name));
          if (!std::isfinite(*v)) throw InputError(fmt::format("{}: {} holds {}, not a finite number", path, name, *v));
          list.push_back(*v);
        }
        continue;
      }
      const BedParam* param = nullptr;
      for (const auto& p : bed_params())
        if (p.section == section.str() && p.key == key.str()) param = &p;
      if (!param) throw InputError(fmt::format("{}: unknown key {} (see --help for the keys and their units)", path, name));
      const auto v = value.value<double>();
      if (!v || value.is_boolean()) throw InputError(fmt::format("{}: {} must be a number in {}", path, name, param->unit));
      check_range(*param, *v, path);
      param->ref(cfg) = *v * param->scale;
      if (!param->model.empty()) model_keys.push_back(param);
    }
  }
  // A key of another contact model would do nothing (the model may be
  // named after it, so checked at the end).
  for (const BedParam* p : model_keys)
    if (!applies(*p, cfg))
      throw InputError(fmt::format("{}: {}.{} applies to contact.model = \"{}\" only (this scene's is \"{}\")", path, p->section, p->key,
                                   p->model, cfg.contacts.model));
  if (cfg.contacts.tangential != "history" && cfg.contacts.model != "linear")
    throw InputError(fmt::format("{}: contact.tangential = \"{}\" applies to contact.model = \"linear\" only (this scene's is \"{}\")",
                                 path, cfg.contacts.tangential, cfg.contacts.model));
}

// Every key a scene file takes, for --help (the numbers from bed_params(),
// the string keys that apply_scene_table reads itself).
inline std::string scene_file_keys() {
  std::string s = "Scene-file keys ([section] key, unit, range):\n";
  BedConfig d;
  for (const auto& p : bed_params())
    s += fmt::format("  [{}] {} ({}; default {:g}): {}\n", p.section, p.key, p.rule().describe(), p.ref(d) / p.scale, p.help);
  return s +
         "  [contact] model = \"linear\" | \"hertz-mindlin\" (the kn/kt keys are linear's, youngs_modulus/poisson_ratio/\n"
         "  impact_velocity Hertz-Mindlin's; docs/ARCHITECTURE.md, contact model)\n"
         "  [contact] tangential = \"history\" | \"slip\" (linear only: slip is Coulomb-capped damping without the tangential\n"
         "  spring or its history)\n"
         "  [impeller] blade = \"retreat\" | \"flat\"; [output] path, settled_dir (strings)\n"
         "  [run] precision = \"double\" | \"float\" (the particles' arithmetic; time, angles and the measurement's sums\n"
         "  stay double)\n"
         "  [run] vessel = \"whole\" | \"half\" (half: the half centred on the sectors, periodic across half a turn,\n"
         "  half the particles; the torque and the bed's sums reported doubled; needs an even number of blades)\n"
         "  [measurement] sectors_deg = [10, 25, 40] (deg, each in (0, 180)); divisions = [2, 3, 4] (integers): every\n"
         "  sector angle with every division count is one measurement system, all evaluated in the same run\n"
         "  [measurement] stress_estimator, strain_velocity, strain_stencil, attrition_sum (strings; the flags' values)\n";
}

inline void apply_scene_file(const std::string& path, BedConfig& cfg) {
  // An empty file or a folder would parse as an empty scene and start the
  // reference case: surely not what was meant.
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(fmt::format("--scene {}: no such file", path));
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(fmt::format("--scene {}: not a file (a folder?)", path));
  if (std::filesystem::file_size(path, ec) == 0) throw InputError(fmt::format("--scene {}: the file is empty", path));
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: {} (line {})", path, e.description(), e.source().begin.line));
  }
  apply_scene_table(root, path, cfg);
}

}  // namespace mixstress
