#pragma once
// Contact parameters per material pair. Each slot of a contact model
// (contact_model.hpp) has its own parameter struct (what the user gives, SI
// units) and its own derived constants, computed once by its `derive`; a
// model's per-pair parameters and constants are the compositions of its
// slots' (`ContactModel::Params`, `ContactModel::Constants<T>`). The table
// below holds both for every pair of materials, typed by the model.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace mixstress {

// The parameters of a slot that has none (no damping, no friction, ...).
struct NoParams {};
template <class T>
struct NoConstants {};
// What a slot that does nothing (no damping, no friction, no rolling)
// declares: no parameters, no constants.
struct EmptySlot {
  using Params = NoParams;
  template <class T>
  using Constants = NoConstants<T>;
  template <class T, class P>
  static Constants<T> derive(const P&) {
    return {};
  }
};

// Damping ratio zeta of a linear spring-dashpot that gives restitution e:
// e = exp(-pi zeta / sqrt(1 - zeta^2)). (The Hertz slots' beta is the same
// expression, hertz_slots.hpp.)
inline double damping_ratio_from_restitution(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

// A slot's parameters taken from a model's composed parameters: the same
// type is copied, a slot without parameters takes none, anything else does
// not compile (giving Hertz parameters to a linear model, say).
template <class Want, class Have>
Want take_slot_params(const Have& have) {
  if constexpr (std::is_same_v<Want, Have>) {
    return have;
  } else {
    static_assert(std::is_empty_v<Want>, "these parameters do not fit the model's slot");
    return Want{};
  }
}

// Symmetric table over materials; entry (a, b) == (b, a).
template <class T, class Model>
struct PairTable {
  using Params = typename Model::Params;
  using Constants = typename Model::template Constants<T>;
  int materials = 0;
  std::vector<Constants> constants;
  std::vector<Params> given;

  explicit PairTable(int n = 0) : materials(n), constants(std::size_t(n) * n), given(std::size_t(n) * n) {}
  // Any model's parameters whose slots fit this model's (Model::take).
  template <class P>
  void set(int a, int b, const P& m) {
    const Params p = Model::take(m);
    given[a * materials + b] = given[b * materials + a] = p;
    constants[a * materials + b] = constants[b * materials + a] = Model::template derive<T>(p);
  }
  const Constants& operator()(int a, int b) const { return constants[a * materials + b]; }
  const Params& pair(int a, int b) const { return given[a * materials + b]; }
};

}  // namespace mixstress
