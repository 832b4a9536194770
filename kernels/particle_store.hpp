#pragma once
// Structure-of-arrays particle store: one flat array per field, indexed by the
// particle's current (sorted) slot. The persistent identity is `id`.
//
// Oriented shapes (sphero-cylinders, see docs/ARCHITECTURE.md) use
// `orientation` and `half_length_m`; for spheres these stay empty and cost
// nothing. Every per-particle array is listed once in `for_each_field`, which
// is what the cell-list permutation walks, so a field added here is moved by
// the sort automatically.
#include <cstdint>
#include <vector>

#include "parallel.hpp"
#include "quaternion.hpp"
#include "vec3.hpp"

namespace mixstress {

// T: the floating-point type of every real field (double unless a scene
// asks for float; both are built and tested).
template <class T = double>
struct ParticleStore {
  std::vector<Vec3<T>> position;          // m
  std::vector<Vec3<T>> velocity;          // m/s
  std::vector<Vec3<T>> angular_velocity;  // rad/s, lab frame
  std::vector<Vec3<T>> force;             // N, contact forces only (gravity is applied in the kick)
  std::vector<Vec3<T>> torque;            // N m, about the particle centre
  std::vector<T> radius;                  // m (sphere radius; rod: cap radius)
  std::vector<T> inv_mass;                // 1/kg
  std::vector<T> inv_inertia;             // 1/(kg m^2), sphere: scalar moment
  std::vector<std::int32_t> material;     // index into the material table
  std::vector<std::int32_t> id;           // persistent id, 0..n-1, survives sorting
  // Oriented shapes only (empty for spheres).
  std::vector<Quat<T>> orientation;       // body -> lab
  std::vector<T> half_length_m;           // half length of the rod's axis segment

  std::size_t size() const { return position.size(); }
  bool oriented() const { return !orientation.empty(); }

  // Every per-particle array with its name: the sort permutes this list and
  // checkpoints store it.
  template <class F>
  void for_each_named_field(F&& f) {
    f("position", position); f("velocity", velocity); f("angular_velocity", angular_velocity);
    f("force", force); f("torque", torque); f("radius", radius); f("inv_mass", inv_mass);
    f("inv_inertia", inv_inertia); f("material", material); f("id", id);
    if (oriented()) { f("orientation", orientation); f("half_length", half_length_m); }
  }
  template <class F>
  void for_each_field(F&& f) {
    for_each_named_field([&](const char*, auto& v) { f(v); });
  }

  void push_back(Vec3<T> x, Vec3<T> v, Vec3<T> w, T r, T inv_m, T inv_i, std::int32_t mat) {
    position.push_back(x); velocity.push_back(v); angular_velocity.push_back(w);
    force.push_back({0, 0, 0}); torque.push_back({0, 0, 0});
    radius.push_back(r); inv_mass.push_back(inv_m); inv_inertia.push_back(inv_i);
    material.push_back(mat); id.push_back(static_cast<std::int32_t>(id.size()));
  }
};

// Raw pointers to the arrays, what a kernel (or a GPU kernel) receives. Taken
// once per kernel call so the loop holds them in registers: stores through
// one field can then never force a reload of another's address.
template <class T>
struct ParticleView {
  Vec3<T>* __restrict position;
  Vec3<T>* __restrict velocity;
  Vec3<T>* __restrict angular_velocity;
  Vec3<T>* __restrict force;
  Vec3<T>* __restrict torque;
  const T* __restrict radius;
  const T* __restrict inv_mass;
  const T* __restrict inv_inertia;
  const std::int32_t* __restrict material;
  const std::int32_t* __restrict id;
};

template <class T>
ParticleView<T> view(ParticleStore<T>& s) {
  return {s.position.data(), s.velocity.data(), s.angular_velocity.data(), s.force.data(), s.torque.data(),
          s.radius.data(), s.inv_mass.data(), s.inv_inertia.data(), s.material.data(), s.id.data()};
}

// Gathers v[k] = v_old[order[k]] through a scratch vector that is kept between
// calls (no allocation once it has grown to size).
template <class X>
void permute_gather(std::vector<X>& v, const std::vector<std::int32_t>& order, std::vector<X>& scratch) {
  const std::int64_t n = static_cast<std::int64_t>(v.size());
  if (scratch.size() != v.size()) scratch.resize(v.size());
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t k = 0; k < n; ++k) scratch[k] = v[order[k]];
  v.swap(scratch);
}

// Same for arrays of `width` consecutive entries per particle (history
// slots), of which only the first used(old index) of each row are moved:
// the rest of a row holds nothing that is read (the contact history
// stores ~1 of 16 slots, a wall history row matters only while the
// particle touches a piece), and moving whole rows made the permutation
// the largest part of a rebuild (4 of 15 M cycles, docs/performance.md).
template <class X, class Used>
void permute_gather_rows(std::vector<X>& v, std::size_t width, const std::vector<std::int32_t>& order, std::vector<X>& scratch,
                         Used used) {
  const std::int64_t n = static_cast<std::int64_t>(order.size());
  if (scratch.size() != v.size()) scratch.resize(v.size());
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
  for (std::int64_t k = 0; k < n; ++k) {
    const std::size_t src = static_cast<std::size_t>(order[k]) * width, dst = static_cast<std::size_t>(k) * width;
    const std::size_t m = static_cast<std::size_t>(used(order[k]));
    for (std::size_t s = 0; s < m; ++s) scratch[dst + s] = v[src + s];
  }
  v.swap(scratch);
}

}  // namespace mixstress
