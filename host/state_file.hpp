#pragma once
// Saving and loading the full state of a simulation (HDF5): everything an
// exact continuation needs, walked through the scene's visit_state
// (Simulation, or RodSimulation of host/rod_simulation.hpp). The scene
// (materials, walls, domain) is rebuilt by the caller from its own inputs; a
// key string describing those inputs is stored and checked, so a state is
// never loaded into a different scene. Every dataset is checksummed
// (hdf5_file.hpp) and the file says so (kStateIntegrity): a state of an
// older version, which no checksum covers, is not taken as a cache and is
// refused by load_state.
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>

#include "hdf5_file.hpp"
#include "simulation.hpp"

namespace mixstress {

// Stored in every state file as "integrity": its datasets carry checksums
// (the 1.10 format's metadata checksums, compact datasets in checksummed
// headers, Fletcher32 chunks) that every read verifies.
inline constexpr const char* kStateIntegrity = "fletcher32 v1";

namespace detail {

template <class T>
struct ElementOf {
  using type = T;
  static constexpr int width = 1;
};
template <class T>
struct ElementOf<Vec3<T>> {
  using type = T;
  static constexpr int width = 3;
};
template <class T>
struct ElementOf<Quat<T>> {
  using type = T;
  static constexpr int width = 4;
};

struct StateWriter {
  h5::File& f;
  template <class X>
  void array(const std::string& name, std::vector<X>& v, std::size_t per_particle) {
    ensure_groups(name);
    using E = typename ElementOf<X>::type;
    const std::size_t cols = ElementOf<X>::width * per_particle;
    const std::size_t rows = cols == 0 ? 0 : v.size() * ElementOf<X>::width / cols;
    f.write(name, reinterpret_cast<const E*>(v.data()), rows, cols);
  }
  template <class X>
  void scalar(const std::string& name, X& x) {
    ensure_groups(name);
    f.write_scalar(name, x);
  }
  template <class X>
  bool optional_scalar(const std::string& name, X& x) {
    scalar(name, x);
    return true;
  }
  void ensure_groups(const std::string& name) {
    for (std::size_t p = name.find('/'); p != std::string::npos; p = name.find('/', p + 1)) {
      const std::string g = name.substr(0, p);
      if (!f.has(g)) f.group(g);
    }
  }
};

struct StateReader {
  const h5::File& f;
  std::size_t particles;
  template <class X>
  void array(const std::string& name, std::vector<X>& v, std::size_t per_particle) {
    using E = typename ElementOf<X>::type;
    v.resize(particles * per_particle);
    f.read(name, reinterpret_cast<E*>(v.data()), v.size() * ElementOf<X>::width);
  }
  template <class X>
  void scalar(const std::string& name, X& x) {
    x = f.read_scalar<X>(name);
  }
  // A field that older files lack: false (and x untouched) if absent.
  template <class X>
  bool optional_scalar(const std::string& name, X& x) {
    if (!f.has(name)) return false;
    x = f.read_scalar<X>(name);
    return true;
  }
};

}  // namespace detail

// `extra` may add the caller's own state (e.g. a run's phase and series).
template <class Sim>
void save_state(Sim& sim, const std::string& path, const std::string& scene_key, const std::function<void(h5::File&)>& extra = nullptr) {
  sim.require_step_end();
  h5::File f = h5::File::create(path);
  f.write_string("integrity", kStateIntegrity);
  f.write_string("scene_key", scene_key);
  f.write_string("cell_key_order", kCellKeyOrder);
  f.write_scalar<std::int32_t>("real_bytes", sizeof(typename Sim::Real));
  f.write_scalar<std::int64_t>("particle_count", static_cast<std::int64_t>(sim.particles.size()));
  f.write_scalar<std::int32_t>("history_slots", sim.settings().history_slots);
  detail::StateWriter w{f};
  sim.save_to(w);
  if (extra) extra(f);
  f.commit();
}

namespace detail {
// How a saved scene key differs from the wanted one: both when short, else
// the inputs that differ (keys are "name v1 key=value key=value ...").
inline std::string key_difference(const std::string& saved, const std::string& wanted) {
  if (saved.size() + wanted.size() < 200) return "(" + saved + "), not for " + wanted;
  // Another kind of file ("rod_mixer settled v1" for "rod_mixer run v1"): said so, not input by input.
  const auto kind = [](const std::string& k) {  // up to the version word (" v1"), "" without one
    for (std::size_t v = k.find(" v"); v != std::string::npos; v = k.find(" v", v + 1))
      if (v + 2 < k.size() && std::isdigit(static_cast<unsigned char>(k[v + 2]))) return k.substr(0, k.find(' ', v + 1));
    return std::string();
  };
  if (!kind(saved).empty() && !kind(wanted).empty() && kind(saved) != kind(wanted))
    return "(it is a '" + kind(saved) + "' file, not a '" + kind(wanted) + "' one)";
  auto tokens = [](const std::string& k) {
    std::vector<std::string> t;
    std::istringstream in(k);
    for (std::string w; in >> w;) t.push_back(w);
    return t;
  };
  // name=value words by their name and, for a name given several times
  // (the measurement's sectors), its k-th time (a key that only one side
  // holds, such as a contact model's, shifts no other); the plain words by
  // position.
  const auto a = tokens(saved), b = tokens(wanted);
  const auto name_of = [](const std::string& w) { return w.substr(0, w.find('=')); };
  const auto keyed = [](const std::string& w) { return w.find('=') != std::string::npos; };
  // Which occurrence word k of t is: among the plain words, or among its name's.
  const auto index_in = [&](const std::vector<std::string>& t, std::size_t k) {
    std::size_t n = 0;
    for (std::size_t j = 0; j < k; ++j) n += keyed(t[k]) ? keyed(t[j]) && name_of(t[j]) == name_of(t[k]) : !keyed(t[j]);
    return n;
  };
  const auto find = [&](const std::vector<std::string>& t, const std::string& w, std::size_t index) -> std::string {
    std::size_t seen = 0;
    for (const std::string& x : t)
      if (keyed(x) == keyed(w) && (!keyed(w) || name_of(x) == name_of(w)) && seen++ == index) return x;
    return "none";
  };
  std::string out;
  int differing = 0;
  const auto note = [&](const std::string& x, const std::string& y) {
    if (x == y || ++differing > 3) return;
    out += out.empty() ? "" : "; ";
    if (x == "none") out += fmt::format("no {} in it where this run has {}", name_of(y), y);
    else if (y == "none") out += fmt::format("its {} where this run has no {}", x, name_of(x));
    else out += fmt::format("its {} where this run has {}", x, y);
  };
  for (std::size_t k = 0; k < a.size(); ++k) note(a[k], find(b, a[k], index_in(a, k)));
  for (std::size_t k = 0; k < b.size(); ++k)
    if (find(a, b[k], index_in(b, k)) == "none") note("none", b[k]);
  if (differing > 3) out += fmt::format("; and {} more", differing - 3);
  return "(" + out + ")";
}

// The cell order a state file's particles are sorted in (files written
// before it was stored were sorted z-y-x).
inline std::string cell_key_order(const h5::File& f) {
  return f.has("cell_key_order") ? f.read_string("cell_key_order") : std::string("z-y-x");
}
// The integrity scheme a state file was written with ("" before checksums).
inline std::string integrity(const h5::File& f) { return f.has("integrity") ? f.read_string("integrity") : std::string(); }
}  // namespace detail

// The key stored in a state file, or "" if the file is missing, unreadable,
// corrupt, written without checksums or sorted in another cell order than
// this build's (a cache to regenerate).
inline std::string state_key(const std::string& path) {
  try {
    const h5::File f = h5::File::open(path);
    if (detail::integrity(f) != kStateIntegrity) return {};
    if (detail::cell_key_order(f) != kCellKeyOrder) return {};
    return f.read_string("scene_key");
  } catch (const std::exception&) {
    return {};
  }
}

// Throws InputError unless the open state file f (at path) was saved for
// scene_key by this version (cell order, checksums) in real_bytes-byte
// reals (any precision with convert_precision).
inline void check_state_header(const h5::File& f, const std::string& path, const std::string& scene_key, int real_bytes,
                               bool convert_precision = false) {
  const std::string key = f.read_string("scene_key");
  if (key != scene_key) throw InputError(path + ": saved for another scene " + detail::key_difference(key, scene_key));
  if (const std::string order = detail::cell_key_order(f); order != kCellKeyOrder)
    throw InputError(path + ": its particles are sorted in cell order " + order + " (an older version); this version sorts " +
                     kCellKeyOrder + " and cannot continue it exactly: start the run again");
  if (const std::string integrity = detail::integrity(f); integrity != kStateIntegrity)
    throw InputError(integrity.empty()
                         ? path + ": written by an older version without checksums: its data cannot be verified; start the run again"
                         : path + ": integrity scheme '" + integrity + "' (another version); this version reads '" + kStateIntegrity + "'");
  if (f.read_scalar<std::int32_t>("real_bytes") != std::int32_t(real_bytes) && !convert_precision)
    throw InputError(path + ": saved with another floating-point precision");
}
// The same before any work is done (a --resume file): throws InputError,
// naming the flag, for a missing, corrupt or other file.
inline void check_state_file(const std::string& flag, const std::string& path, const std::string& scene_key, int real_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(flag + " " + path + (std::filesystem::exists(path, ec) ? ": not a file" : ": no such file"));
  try {
    check_state_header(h5::File::open(path), path, scene_key, real_bytes);
  } catch (const InputError& e) {
    throw InputError(flag + ": " + e.what());
  } catch (const std::exception& e) {
    throw InputError(flag + " " + path + ": not a state file of this program (" + e.what() + ")");
  }
}

// Loads into a simulation whose scene was built like the saved one (same
// walls, materials, domain and settings) but holds no particles yet.
// convert_precision: a state of the other precision is read converted
// (HDF5 rounds double to the nearest float), else refused.
template <class Sim>
void load_state(Sim& sim, const std::string& path, const std::string& scene_key,
                const std::function<void(const h5::File&)>& extra = nullptr, bool convert_precision = false) {
  const h5::File f = h5::File::open(path);
  check_state_header(f, path, scene_key, int(sizeof(typename Sim::Real)), convert_precision);
  sim.set_history_slots_of_saved_state(f.read_scalar<std::int32_t>("history_slots"));
  const std::size_t n = static_cast<std::size_t>(f.read_scalar<std::int64_t>("particle_count"));
  detail::StateReader r{f, n};
  sim.visit_state(r);
  // Checksums catch a damaged file; this catches a state that was wrong when
  // it was written (a run saves no NaN: it stops with an error instead).
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    const Vec3<typename Sim::Real>&p = sim.particles.position[i], &v = sim.particles.velocity[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)))
      throw InputError(path + ": particle " + std::to_string(sim.particles.id[i]) + " has a position or velocity that is not finite");
  }
  if (extra) extra(f);
  sim.resume_loaded_state();
}

}  // namespace mixstress
