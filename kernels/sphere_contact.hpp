#pragma once
// Contact detection between two spheres: the geometry the force models take.
// Oriented shapes add their own detection with the same output.
#include "contact_model.hpp"

namespace mixstress {

// The contact geometry of two spheres known to overlap, from the centre
// offset d = x_i - x_j (the pair pass's lanes hold d, not the positions).
template <class T>
MIXSTRESS_INLINE ContactGeometry<T> sphere_sphere_geometry(Vec3<T> d, T ri, T rj) {
  ContactGeometry<T> g;
  const T dist = std::sqrt(norm2(d));
  g.normal = (T(1) / dist) * d;
  g.overlap = ri + rj - dist;
  const T half = T(0.5) * g.overlap;
  g.branch_i = -(ri - half) * g.normal;
  g.branch_j = (rj - half) * g.normal;
  return g;
}
template <class T>
MIXSTRESS_INLINE ContactGeometry<T> sphere_sphere_geometry(Vec3<T> xi, T ri, Vec3<T> xj, T rj) {
  return sphere_sphere_geometry(xi - xj, ri, rj);
}

// Returns false when the spheres do not overlap.
template <class T>
MIXSTRESS_INLINE bool sphere_sphere_contact(Vec3<T> xi, T ri, Vec3<T> xj, T rj, ContactGeometry<T>& g) {
  const T rsum = ri + rj;
  if (norm2(xi - xj) >= rsum * rsum) return false;
  g = sphere_sphere_geometry(xi, ri, xj, rj);
  return true;
}

}  // namespace mixstress
