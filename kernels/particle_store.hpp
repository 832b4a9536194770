#pragma once
// Structure-of-arrays particle store: one flat array per field, indexed by the
// particle's current (sorted) slot. The persistent identity is `id`.
//
// Oriented shapes (sphero-cylinders, see docs/ARCHITECTURE.md) use
// `orientation`, `half_length`, the lab angular momentum (their state; the
// lab angular velocity is derived from it) and the axial moment; for spheres
// these stay empty and cost nothing.
#include <cstdint>
#include <type_traits>
#include <vector>

#include "parallel.hpp"
#include "quaternion.hpp"
#include "vec3.hpp"

namespace mixstress {

// Every per-particle array, listed once: (type, name, access in kernels,
// shape group, unit and meaning). The store's members, the kernels' view,
// the record that push_back takes, the sort's permutation and the state
// files are all generated from this list, so a field added here is stored,
// moved, viewed and saved without a second list to forget. Group `all`:
// every particle; group `oriented`: present (and permuted, saved) only in a
// store of oriented shapes, empty for spheres.
// clang-format off
#define MIXSTRESS_PARTICLE_FIELDS(X)                                                              \
  X(Vec3<T>, position, rw, all)              /* m */                                                \
  X(Vec3<T>, velocity, rw, all)              /* m/s */                                              \
  X(Vec3<T>, angular_velocity, rw, all)      /* rad/s, lab frame */                                 \
  X(Vec3<T>, force, rw, all)                 /* N, contact forces only (gravity is in the kick) */  \
  X(Vec3<T>, torque, rw, all)                /* N m, about the particle centre */                   \
  X(T, radius, ro, all)                      /* m (sphere radius; rod: cap radius) */               \
  X(T, inv_mass, ro, all)                    /* 1/kg */                                             \
  X(T, inv_inertia, ro, all)                 /* 1/(kg m^2), sphere: scalar moment; rod: 1/I_perp */ \
  X(std::int32_t, material, ro, all)         /* index into the material table */                    \
  X(std::int32_t, id, ro, all)               /* persistent id, 0..n-1, survives sorting */          \
  X(Quat<T>, orientation, rw, oriented)      /* body -> lab */                                      \
  X(T, half_length, ro, oriented)            /* m, half length of the rod's axis segment */        \
  X(Vec3<T>, angular_momentum, rw, oriented) /* kg m^2/s, lab frame: the rotational state */         \
  X(T, inv_inertia_axial, ro, oriented)      /* 1/(kg m^2), about the rod's axis */
// clang-format on

namespace detail {
// A field's pointer type in the kernels' view: rw fields writable, ro const.
template <class X, bool writable>
using ViewPointer = std::conditional_t<writable, X*, const X*>;
inline constexpr bool kViewWritable_rw = true, kViewWritable_ro = false;
}  // namespace detail

// T: the floating-point type of every real field (double unless a scene
// asks for float; both are built and tested).
template <class T = double>
struct ParticleStore {
#define MIXSTRESS_STORE_MEMBER(type, name, access, group) std::vector<type> name;
  MIXSTRESS_PARTICLE_FIELDS(MIXSTRESS_STORE_MEMBER)
#undef MIXSTRESS_STORE_MEMBER
  // A store of oriented shapes holds the `oriented` group too; set before
  // the first particle is added.
  bool with_orientation = false;

  std::size_t size() const { return position.size(); }
  bool oriented() const { return with_orientation; }

  // One particle's values, field by field (what push_back appends).
  struct Record {
#define MIXSTRESS_RECORD_MEMBER(type, name, access, group) type name{};
    MIXSTRESS_PARTICLE_FIELDS(MIXSTRESS_RECORD_MEMBER)
#undef MIXSTRESS_RECORD_MEMBER
  };

  // Every per-particle array of this store with its name: the sort permutes
  // this list and checkpoints store it.
  template <class F>
  void for_each_named_field(F&& f) {
#define MIXSTRESS_VISIT_FIELD(type, name, access, group) \
  if (in_store(#group)) f(#name, name);
    MIXSTRESS_PARTICLE_FIELDS(MIXSTRESS_VISIT_FIELD)
#undef MIXSTRESS_VISIT_FIELD
  }
  template <class F>
  void for_each_field(F&& f) {
    for_each_named_field([&](const char*, auto& v) { f(v); });
  }

  // Appends a particle; its id is its index (the record's id is ignored).
  void push_back(Record r) {
    r.id = static_cast<std::int32_t>(id.size());
#define MIXSTRESS_PUSH_FIELD(type, name, access, group) \
  if (in_store(#group)) name.push_back(r.name);
    MIXSTRESS_PARTICLE_FIELDS(MIXSTRESS_PUSH_FIELD)
#undef MIXSTRESS_PUSH_FIELD
  }

 private:
  bool in_store(const char* group) const { return group[0] == 'a' || with_orientation; }
};

// Raw pointers to the arrays, what a kernel (or a GPU kernel) receives. Taken
// once per kernel call so the loop holds them in registers: stores through
// one field can then never force a reload of another's address. Fields of
// a group the store does not hold are null.
template <class T>
struct ParticleView {
#define MIXSTRESS_VIEW_MEMBER(type, name, access, group) detail::ViewPointer<type, detail::kViewWritable_##access> __restrict name;
  MIXSTRESS_PARTICLE_FIELDS(MIXSTRESS_VIEW_MEMBER)
#undef MIXSTRESS_VIEW_MEMBER
};

template <class T>
ParticleView<T> view(ParticleStore<T>& s) {
  ParticleView<T> v;
#define MIXSTRESS_VIEW_FIELD(type, name, access, group) v.name = s.name.empty() ? nullptr : s.name.data();
  MIXSTRESS_PARTICLE_FIELDS(MIXSTRESS_VIEW_FIELD)
#undef MIXSTRESS_VIEW_FIELD
  return v;
}

}  // namespace mixstress
