#pragma once
// Analytic wall pieces. Each has contact(p, r, ...) in its own frame: it
// returns false when the sphere at p of radius r does not touch it, else the
// unit normal (from the wall towards the sphere centre) and the overlap.
// Prisms are 2D shapes extruded along z between z0 and z1: the solid hub and
// shaft (disc), flat blades (rectangle) and curved blades (arc band).
#include <algorithm>
#include <cmath>

#include "vec3.hpp"

namespace mixstress {

template <class T>
struct PlaneWall {
  Vec3<T> point;   // m, a point on the plane
  Vec3<T> normal;  // unit, towards the particles
  // Branch-free (n and overlap are set either way), as is the cylinder's:
  // the wall pass lists every candidate and counts the touching ones.
  MIXSTRESS_INLINE bool contact(Vec3<T> p, T r, Vec3<T>& n, T& overlap) const {
    const T s = dot(p - point, normal);
    n = normal;
    overlap = r - s;
    return s < r;
  }
};

// Inside of a vertical cylinder on the z axis (the vessel wall).
template <class T>
struct CylinderInsideWall {
  T radius;  // m
  MIXSTRESS_INLINE bool contact(Vec3<T> p, T r, Vec3<T>& n, T& overlap) const {
    const T rho = std::sqrt(p.x * p.x + p.y * p.y);
    const T inv_rho = T(1) / rho;  // rho = 0 (on the axis) gives no contact unless r >= radius
    n = Vec3<T>{-p.x * inv_rho, -p.y * inv_rho, T(0)};
    overlap = rho + r - radius;
    return overlap > T(0);
  }
};

// Closest point of a 2D shape to q; if q is inside, the depth and outward
// normal of the nearest edge.
template <class T>
struct Closest2D {
  T cx, cy;
  bool inside;
  T depth, nx, ny;
};

template <class T>
struct DiscShape {
  T cx, cy, radius;
  T bound() const { return std::sqrt(cx * cx + cy * cy) + radius; }
  MIXSTRESS_INLINE Closest2D<T> closest(T qx, T qy) const {
    const T dx = qx - cx, dy = qy - cy;
    const T rho = std::sqrt(dx * dx + dy * dy);
    Closest2D<T> c{};
    if (rho > radius) {
      c.cx = cx + radius * dx / rho;
      c.cy = cy + radius * dy / rho;
      c.inside = false;
    } else {
      c.inside = true;
      c.depth = radius - rho;
      if (rho > T(0)) {
        c.nx = dx / rho;
        c.ny = dy / rho;
      } else {
        c.nx = 1;
        c.ny = 0;
      }
    }
    return c;
  }
};

// Rectangle along the direction at angle `angle` from the origin: along-axis
// coordinate u in [u0, u1], across v in [-half_thickness, half_thickness].
template <class T>
struct RectangleShape {
  T ux, uy;  // unit direction of the long axis
  T u0, u1, half_thickness;
  static RectangleShape make(T angle, T u0, T u1, T half_thickness) { return {std::cos(angle), std::sin(angle), u0, u1, half_thickness}; }
  T bound() const { return std::sqrt(u1 * u1 + half_thickness * half_thickness); }
  MIXSTRESS_INLINE Closest2D<T> closest(T qx, T qy) const {
    const T u = qx * ux + qy * uy, v = -qx * uy + qy * ux;
    const T cu = std::clamp(u, u0, u1), cv = std::clamp(v, -half_thickness, half_thickness);
    Closest2D<T> c{};
    if (cu != u || cv != v) {
      c.inside = false;
      c.cx = cu * ux - cv * uy;
      c.cy = cu * uy + cv * ux;
      return c;
    }
    c.inside = true;
    // Nearest edge: (depth, normal in (u, v)).
    T d = u - u0, nu = -1, nv = 0;
    if (u1 - u < d) {
      d = u1 - u;
      nu = 1;
      nv = 0;
    }
    if (half_thickness - v < d) {
      d = half_thickness - v;
      nu = 0;
      nv = 1;
    }
    if (v + half_thickness < d) {
      d = v + half_thickness;
      nu = 0;
      nv = -1;
    }
    c.depth = d;
    c.nx = nu * ux - nv * uy;
    c.ny = nu * uy + nv * ux;
    return c;
  }
};

// Band of a circular arc: points centre + rho (sin a, cos a) with
// rho in [arc_radius - h, arc_radius + h], a in [a0, a1] (a1 - a0 < pi).
// Angles are compared relative to the middle of the range, so a band may
// straddle the +-pi cut of atan2.
template <class T>
struct ArcBandShape {
  T cx, cy, arc_radius, half_thickness, a0, a1;
  T bound() const { return std::sqrt(cx * cx + cy * cy) + arc_radius + half_thickness; }
  // Closest point of the radial end segment at angle a.
  void end_point(T a, T qx, T qy, T& px, T& py) const {
    const T sx = std::sin(a), sy = std::cos(a);
    const T t = std::clamp((qx - cx) * sx + (qy - cy) * sy, arc_radius - half_thickness, arc_radius + half_thickness);
    px = cx + t * sx;
    py = cy + t * sy;
  }
  MIXSTRESS_INLINE Closest2D<T> closest(T qx, T qy) const {
    const T wx = qx - cx, wy = qy - cy;
    const T rho = std::sqrt(wx * wx + wy * wy);
    const T half_span = T(0.5) * (a1 - a0);
    const T rel = std::remainder(std::atan2(wx, wy) - T(0.5) * (a0 + a1), T(2 * M_PI));
    const T rin = arc_radius - half_thickness, rout = arc_radius + half_thickness;
    Closest2D<T> c{};
    if (std::abs(rel) <= half_span) {
      const T ux = wx / rho, uy = wy / rho;
      if (rho < rin || rho > rout) {
        const T rc = rho < rin ? rin : rout;
        c.inside = false;
        c.cx = cx + rc * ux;
        c.cy = cy + rc * uy;
        return c;
      }
      c.inside = true;
      T d = rho - rin, nx = -ux, ny = -uy;
      if (rout - rho < d) {
        d = rout - rho;
        nx = ux;
        ny = uy;
      }
      const T d0 = rho * std::sin(rel + half_span), d1 = rho * std::sin(half_span - rel);
      // Tangent of increasing angle at a: (cos a, -sin a).
      if (d0 < d) {
        d = d0;
        nx = -std::cos(a0);
        ny = std::sin(a0);
      }
      if (d1 < d) {
        d = d1;
        nx = std::cos(a1);
        ny = -std::sin(a1);
      }
      c.depth = d;
      c.nx = nx;
      c.ny = ny;
      return c;
    }
    T p0x, p0y, p1x, p1y;
    end_point(a0, qx, qy, p0x, p0y);
    end_point(a1, qx, qy, p1x, p1y);
    const T d0 = (qx - p0x) * (qx - p0x) + (qy - p0y) * (qy - p0y);
    const T d1 = (qx - p1x) * (qx - p1x) + (qy - p1y) * (qy - p1y);
    c.inside = false;
    if (d0 <= d1) {
      c.cx = p0x;
      c.cy = p0y;
    } else {
      c.cx = p1x;
      c.cy = p1y;
    }
    return c;
  }
};

// A 2D shape extruded between z0 and z1 (closed at both ends).
template <class T, class Shape>
struct Prism {
  Shape shape;
  T z0, z1;        // m
  T bound_radius;  // m, no point of the piece is farther from the z axis

  static Prism make(const Shape& s, T z0, T z1) { return {s, z0, z1, s.bound()}; }

  // The nearest point of the solid to p: outside, the offset p - q from it;
  // inside, the depth and outward normal of the nearest face. contact() and
  // signed_distance() share it so that the two cannot disagree.
  struct Nearest {
    bool outside;
    Vec3<T> offset;  // m, p - q (outside)
    T depth;         // m (inside)
    Vec3<T> n;       // unit, outward (inside)
  };
  MIXSTRESS_INLINE Nearest nearest(Vec3<T> p) const {
    const Closest2D<T> c = shape.closest(p.x, p.y);
    Nearest m{};
    if (!c.inside || p.z > z1 || p.z < z0) {
      const Vec3<T> q = c.inside ? Vec3<T>{p.x, p.y, std::clamp(p.z, z0, z1)} : Vec3<T>{c.cx, c.cy, std::clamp(p.z, z0, z1)};
      m.outside = true;
      m.offset = p - q;
      return m;
    }
    // Centre inside the solid: push out through the nearest face.
    m.outside = false;
    m.depth = c.depth;
    m.n = Vec3<T>{c.nx, c.ny, T(0)};
    if (z1 - p.z < m.depth) {
      m.depth = z1 - p.z;
      m.n = Vec3<T>{0, 0, 1};
    }
    if (p.z - z0 < m.depth) {
      m.depth = p.z - z0;
      m.n = Vec3<T>{0, 0, -1};
    }
    return m;
  }

  MIXSTRESS_INLINE bool contact(Vec3<T> p, T r, Vec3<T>& n, T& overlap) const {
    if (p.z - r >= z1 || p.z + r <= z0) return false;
    const T reach = bound_radius + r;
    if (p.x * p.x + p.y * p.y >= reach * reach) return false;
    const Nearest m = nearest(p);
    if (m.outside) {
      const T dist2 = norm2(m.offset);
      if (dist2 >= r * r) return false;
      const T dist = std::sqrt(dist2);
      n = (T(1) / dist) * m.offset;
      overlap = r - dist;
      return true;
    }
    n = m.n;
    overlap = r + m.depth;
    return true;
  }

  // Distance from p to the solid, negative inside (minus the depth), and
  // the unit normal from the solid towards p. Convex in p for a convex
  // shape (disc, rectangle): the capsule kernels minimise it along an axis.
  // On the surface (distance 0) the normal is undefined (NaN).
  MIXSTRESS_INLINE T signed_distance(Vec3<T> p, Vec3<T>& n) const {
    const Nearest m = nearest(p);
    if (m.outside) {
      const T dist = std::sqrt(norm2(m.offset));
      n = (T(1) / dist) * m.offset;
      return dist;
    }
    n = m.n;
    return -m.depth;
  }
};

template <class T>
using DiscPrism = Prism<T, DiscShape<T>>;
template <class T>
using RectanglePrism = Prism<T, RectangleShape<T>>;
template <class T>
using ArcBandPrism = Prism<T, ArcBandShape<T>>;

}  // namespace mixstress
