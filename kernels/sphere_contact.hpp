#pragma once
// Contact detection between two spheres: the geometry the force models take.
// Oriented shapes add their own detection with the same output.
#include "contact_model.hpp"

namespace mixstress {

// Returns false when the spheres do not overlap.
template <class T>
MIXSTRESS_INLINE bool sphere_sphere_contact(Vec3<T> xi, T ri, Vec3<T> xj, T rj, ContactGeometry<T>& g) {
  const Vec3<T> d = xi - xj;
  const T dist2 = norm2(d);
  const T rsum = ri + rj;
  if (dist2 >= rsum * rsum) return false;
  const T dist = std::sqrt(dist2);
  g.normal = (T(1) / dist) * d;
  g.overlap = rsum - dist;
  const T half = T(0.5) * g.overlap;
  g.branch_i = -(ri - half) * g.normal;
  g.branch_j = (rj - half) * g.normal;
  return true;
}

}  // namespace mixstress
