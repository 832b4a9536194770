#pragma once
// Contact detection between two spheres: the geometry the force models take.
// Oriented shapes add their own detection with the same output.
#include "contact_model.hpp"

namespace mixstress {

// The contact geometry of two spheres known to overlap.
template <class T>
MIXSTRESS_INLINE ContactGeometry<T> sphere_sphere_geometry(Vec3<T> xi, T ri, Vec3<T> xj, T rj) {
  ContactGeometry<T> g;
  const Vec3<T> d = xi - xj;
  const T dist = std::sqrt(norm2(d));
  g.normal = (T(1) / dist) * d;
  g.overlap = ri + rj - dist;
  const T half = T(0.5) * g.overlap;
  g.branch_i = -(ri - half) * g.normal;
  g.branch_j = (rj - half) * g.normal;
  return g;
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
