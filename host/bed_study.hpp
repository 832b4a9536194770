#pragma once
// The agitated bed's trade study (agitated_bed --study FILE): named
// variants of the reference scene (the command line's), each a set of
// scene-file keys, measured over the same window and compared with the
// reference. The study file (TOML):
//   [study]     revolutions = 1   (the measured window of every variant)
//   [[variant]] name = "interval_15"
//               measurement.interval_deg = 15    (scene-file keys)
// A variant that changes only what is measured (measurement, attrition,
// output, guards) starts from the reference's state at the start of its
// measurement (the common steady state: spin-up is paid once); one that
// changes what the state holds or how it evolves (sizes, contacts, time
// step, geometry) settles (cached by its inputs' hash) and spins up on its
// own. The plan says which, and why.
#include <toml++/toml.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "bed_checks.hpp"
#include "bed_config_file.hpp"
#include "bed_run_state.hpp"

namespace mixstress {

struct BedStudyVariant {
  std::string name;  // the file stem in the study's folder ("reference" first)
  BedConfig cfg;
  bool from_steady_state = false;
  std::string changes;  // "measurement.interval_deg=15, ..." (what differs from the reference)
};

namespace detail {
// The keys whose value differs between two scenes, as "key=value" (the
// variant's), and whether any of them shapes the steady state.
inline std::string scene_changes(const BedConfig& ref, const BedConfig& v, bool& shapes_state) {
  std::string out;
  auto add = [&](const std::string& what, bool shapes) {
    out.append(out.empty() ? "" : ", ").append(what);
    shapes_state = shapes_state || shapes;
  };
  BedConfig a = ref, b = v;
  for (const auto& p : bed_params())
    if (p.ref(a) != p.ref(b)) add(fmt::format("{}.{}={:g}", p.section, p.key, p.ref(b) / p.scale), shapes_the_steady_state(p));
  if (ref.blade != v.blade) add("impeller.blade=" + v.blade, true);
  if (ref.contacts.model != v.contacts.model) add("contact.model=" + v.contacts.model, true);
  if (ref.contacts.tangential != v.contacts.tangential) add("contact.tangential=" + v.contacts.tangential, true);
  if (ref.precision != v.precision) add("run.precision=" + v.precision, false);  // (the common steady state, converted)
  if (ref.vessel != v.vessel) add("run.vessel=" + v.vessel, true);               // another bed: settled and spun up on its own
  for (const auto& o : estimator_options())
    if (o.value(ref.measurement.estimator) != o.value(v.measurement.estimator))
      add(std::string("measurement.") + o.key + "=" + o.value(v.measurement.estimator), false);
  if (ref.measurement.sectors_deg != v.measurement.sectors_deg) add("measurement.sectors_deg", false);
  if (ref.measurement.divisions != v.measurement.divisions) add("measurement.divisions", false);
  return out;
}

inline bool plain_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return s.front() != '.';
}
}  // namespace detail

// The reference (the given scene, measured over the study's window) and
// every variant, with their outputs in dir. InputError names the file, the
// variant and the key.
inline std::vector<BedStudyVariant> read_bed_study(const std::string& path, const BedConfig& reference, const std::string& dir) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("--study {}: {} (line {})", path, e.description(), e.source().begin.line));
  }
  for (const auto& [key, node] : root)
    if (key.str() != "study" && key.str() != "variant")
      throw InputError(fmt::format("--study {}: unknown top-level key '{}' (expected [study] and [[variant]])", path, key.str()));
  BedConfig ref = reference;
  if (const toml::table* s = root["study"].as_table()) {
    for (const auto& [key, node] : *s)
      if (key.str() != "revolutions")
        throw InputError(fmt::format("--study {}: unknown key study.{} (expected revolutions)", path, key.str()));
    if (const auto r = (*s)["revolutions"].value<double>()) {
      if (!(*r > 0 && *r <= 100)) throw InputError(fmt::format("--study {}: study.revolutions = {:g} out of (0, 100] rev", path, *r));
      ref.revolutions = *r;
    }
  }
  ref.output = (std::filesystem::path(dir) / "reference.h5").string();
  std::vector<BedStudyVariant> out{{"reference", ref, false, ""}};
  const toml::array* variants = root["variant"].as_array();
  if (!variants || variants->empty())
    throw InputError(fmt::format("--study {}: no [[variant]] (the study would be the reference alone)", path));
  std::set<std::string> names{"reference"};
  for (std::size_t k = 0; k < variants->size(); ++k) {
    const toml::table* t = (*variants)[k].as_table();
    const auto name = t ? (*t)["name"].value<std::string>() : std::nullopt;
    const std::string where = fmt::format("--study {}: variant {}", path, k + 1);
    if (!name || !detail::plain_name(*name))
      throw InputError(where + ": needs name = \"...\" (letters, digits, '_', '-', '.'; it names the variant's files)");
    if (!names.insert(*name).second) throw InputError(fmt::format("{}: the name \"{}\" is taken", where, *name));
    const auto ends_with = [&](const std::string& tail) {
      return name->size() >= tail.size() && name->rfind(tail) == name->size() - tail.size();
    };
    if (ends_with(".summary") || ends_with(".checkpoint") || *name == "reference_steady_state")
      throw InputError(fmt::format(
          "{}: the name \"{}\" would name one of the study's own files (a summary, a checkpoint, the steady state)", where, *name));
    toml::table sections = *t;
    sections.erase("name");
    BedStudyVariant v{*name, ref, false, ""};
    apply_scene_table(sections, where + " (" + *name + ")", v.cfg);
    validate_bed_config(v.cfg);
    bool shapes = false;
    v.changes = detail::scene_changes(ref, v.cfg, shapes);
    if (v.changes.empty()) throw InputError(fmt::format("{} ({}): changes nothing of the reference", where, *name));
    v.from_steady_state = !shapes;
    v.cfg.output = (std::filesystem::path(dir) / (*name + ".h5")).string();
    out.push_back(std::move(v));
  }
  return out;
}

// This process's share of a study launched under mpirun (Open MPI's or a
// PMI launcher's environment): variant k runs on rank k % size.
struct StudyRank {
  int rank = 0, size = 1;
};
inline StudyRank study_rank() {
  for (auto [r, s] : {std::pair{"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"}, {"PMI_RANK", "PMI_SIZE"}}) {
    const char *rank = std::getenv(r), *size = std::getenv(s);
    if (rank && size) {
      const int n = std::atoi(size), k = std::atoi(rank);
      if (n >= 1 && k >= 0 && k < n) return {k, n};
    }
  }
  return {};
}

}  // namespace mixstress
