#pragma once
// A box of rods (scenarios/rod_box.cpp, tests/test_rod_box.cpp): N
// sphero-cylinders of aspect ratio AR = (2a + d) / d (a the half length of
// the axis segment, d = 2r; AR 1 is a sphere) placed without overlaps at
// random positions and orientations in a loose layer above the base of a
// square box, to be poured under gravity; and the measures of the settled
// bed: its solid fraction, contact numbers and orientational order.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <vector>

#include "../kernels/capsule_geometry.hpp"
#include "../kernels/contact_model.hpp"
#include "../kernels/wall_geometry.hpp"
#include "../kernels/particle_store.hpp"
#include "../kernels/quaternion.hpp"
#include "errors.hpp"
#include "random.hpp"

namespace mixstress {

struct RodBoxSpec {
  std::size_t rods = 400;
  double stiffness_N_m = 1e4;  // normal spring; the tangential one 0.825 x
  double restitution = 0.5;
  double friction = 0.3;  // sliding, rod-rod and rod-wall
  double density_kg_m3 = 1300;
  double aspect_ratio = 3;  // (2a + d) / d, >= 1
  double diameter_m = 3e-3;
  double box_m = 0;  // side of the square base; 0: rod_box_side
  std::uint64_t seed = 1;

  double radius_m() const { return 0.5 * diameter_m; }
  double half_length_m() const { return 0.5 * (aspect_ratio - 1) * diameter_m; }
  double rod_volume_m3() const { return capsule_volume(radius_m(), half_length_m()); }
  double rod_length_m() const { return aspect_ratio * diameter_m; }
};

// The side of the base when none is given: a bed about as tall as wide at a
// solid fraction of 0.55, and at least three rod lengths, so the rods can
// lie in any direction away from the side walls.
inline double rod_box_side(const RodBoxSpec& s) {
  if (s.box_m > 0) return s.box_m;
  return std::max(3 * s.rod_length_m(), std::cbrt(double(s.rods) * s.rod_volume_m3() / 0.55));
}

// The gap between the surfaces of any two placed rods and of a rod and the
// box: no contact at the start.
inline double rod_box_gap_m(const RodBoxSpec& s) { return 0.05 * s.diameter_m; }

struct RodPlacement {
  Vec3<double> centre;
  Quat<double> orientation;  // body z (the axis) -> lab
};

// The rotation taking body z to the unit vector e (about z x e).
inline Quat<double> quat_z_to(Vec3<double> e) {
  if (e.z < -1 + 1e-12) return {0, 1, 0, 0};
  return normalized(Quat<double>{1 + e.z, -e.y, e.x, 0});
}

// A direction uniform on the unit sphere.
inline Vec3<double> random_direction(SplitMix64& rng) {
  const double z = rng.uniform(-1, 1), phi = rng.uniform(0, 2 * M_PI), s = std::sqrt(std::max(0.0, 1 - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

// Random sequential placement, the loop of every scene's fill: each rod at
// a uniform orientation and a position from draw(rng, e, H, centre) (which
// returns whether that capsule lies in the region up to the height H), kept
// if its surface is at least the gap from every rod kept before (the exact
// distance of the axis segments, capsules_within, over a grid of cells of
// the bounding diameter); H grows by 10 % whenever 2,000 tries in a row
// fail. (A lattice at the bounding diameter, the other way to have no
// overlaps, is 1 / AR^2 as dense and makes long rods fall from metres.)
template <class Draw>
std::vector<RodPlacement> random_sequential_rods(std::size_t count, double a, double r, double gap, std::uint64_t seed, double& H,
                                                 Draw&& draw) {
  const double bound = 2 * (a + r) + gap;  // centres farther apart than this cannot be within the gap
  SplitMix64 rng(seed);
  std::vector<RodPlacement> rods;
  rods.reserve(count);
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> cells;
  auto cell_of = [&](double x) { return std::int64_t(std::floor(x / bound)); };
  auto key = [](std::int64_t i, std::int64_t j, std::int64_t k) {
    return ((k + 1) * (std::int64_t(1) << 20) + j + 1) * (std::int64_t(1) << 20) + i + 1;
  };
  int failures = 0;
  while (rods.size() < count) {
    const Vec3<double> e = random_direction(rng);
    Vec3<double> c;
    bool clear = draw(rng, e, H, c);
    const std::int64_t ci = cell_of(c.x), cj = cell_of(c.y), ck = cell_of(c.z);
    for (std::int64_t dk = -1; clear && dk <= 1; ++dk)
      for (std::int64_t dj = -1; clear && dj <= 1; ++dj)
        for (std::int64_t di = -1; clear && di <= 1; ++di) {
          const auto it = cells.find(key(ci + di, cj + dj, ck + dk));
          if (it == cells.end()) continue;
          for (std::int32_t o : it->second) {
            const RodPlacement& p = rods[o];
            if (capsules_within(c, e, a, r, p.centre, rotate(p.orientation, Vec3<double>{0, 0, 1}), a, r, gap)) {
              clear = false;
              break;
            }
          }
        }
    if (!clear) {
      if (++failures >= 2000) {
        H *= 1.1;
        failures = 0;
      }
      continue;
    }
    failures = 0;
    cells[key(ci, cj, ck)].push_back(std::int32_t(rods.size()));
    rods.push_back({c, quat_z_to(e)});
  }
  return rods;
}

// The box [0, L]^2 x [0, H): H starts at the height of the rods at a solid
// fraction of 0.15. Returns the rods and sets fill_top_m to the layer's
// height.
inline std::vector<RodPlacement> place_rods(const RodBoxSpec& s, double& fill_top_m) {
  const double L = rod_box_side(s), r = s.radius_m(), a = s.half_length_m(), gap = rod_box_gap_m(s);
  if (L < 2 * (r + gap) + 1e-9 || L <= 2 * (a + r + gap))
    throw InputError(
        fmt::format("the box side {:.4g} mm is too small for rods {:.4g} mm long (it must exceed their length plus 2 gaps of {:.4g} mm)",
                    L * 1e3, s.rod_length_m() * 1e3, gap * 1e3));
  double H = std::max(2 * (a + r + gap), double(s.rods) * s.rod_volume_m3() / (0.15 * L * L));
  std::vector<RodPlacement> rods =
      random_sequential_rods(s.rods, a, r, gap, s.seed, H, [&](SplitMix64& rng, Vec3<double> e, double h, Vec3<double>& c) {
        // The centre's range that keeps the whole capsule (axis +- a e,
        // radius r) the gap inside the walls and above the base.
        const double ex = a * std::abs(e.x) + r + gap, ey = a * std::abs(e.y) + r + gap, ez = a * std::abs(e.z) + r + gap;
        c = {rng.uniform(ex, L - ex), rng.uniform(ey, L - ey), rng.uniform(ez, std::max(ez, h - ez))};
        return c.z + ez <= h;
      });
  fill_top_m = H;
  return rods;
}

// The largest eigenvalue of a symmetric 3 x 3 matrix (the trigonometric
// solution of its characteristic cubic).
inline double largest_eigenvalue(const std::array<std::array<double, 3>, 3>& m) {
  const double p1 = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
  const double q = (m[0][0] + m[1][1] + m[2][2]) / 3;
  const double p2 = (m[0][0] - q) * (m[0][0] - q) + (m[1][1] - q) * (m[1][1] - q) + (m[2][2] - q) * (m[2][2] - q) + 2 * p1;
  const double p = std::sqrt(p2 / 6);
  if (p == 0) return q;
  std::array<std::array<double, 3>, 3> b;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) b[i][j] = (m[i][j] - (i == j ? q : 0)) / p;
  const double det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) +
                     b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
  const double phi = std::acos(std::clamp(det / 2, -1.0, 1.0)) / 3;
  return q + 2 * p * std::cos(phi);
}

// Orientational order of a set of unit axes: the nematic S, the largest
// eigenvalue of Q = <(3 e e^T - I) / 2> (1 all aligned, ~0 isotropic), and
// the vertical order <P2(e_z)> = <(3 e_z^2 - 1) / 2> (1 all vertical, -1/2
// all horizontal, 0 isotropic).
struct OrientationOrder {
  double nematic_S = 0;
  double vertical_P2 = 0;
};

inline OrientationOrder orientation_order(const std::vector<Vec3<double>>& axes) {
  std::array<std::array<double, 3>, 3> q{};
  double p2 = 0;
  for (const Vec3<double>& e : axes) {
    const double v[3] = {e.x, e.y, e.z};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) q[i][j] += 1.5 * v[i] * v[j] - (i == j ? 0.5 : 0);
    p2 += 1.5 * e.z * e.z - 0.5;
  }
  const double n = double(std::max<std::size_t>(axes.size(), 1));
  for (auto& row : q)
    for (double& x : row) x /= n;
  return {largest_eigenvalue(q), p2 / n};
}

// The measures of a bed of rods on the base z = 0 of a box of side L.
struct RodBedMeasures {
  double rod_volume_m3 = 0;      // sum of the capsules' volumes
  double height_centroid_m = 0;  // 2 <z_centre>: the height of a uniform bed with the rods' mean height
  double height_top_m = 0;       // highest point of any rod
  double fraction_centroid = 0;  // volume / (L^2 height_centroid)
  double fraction_top = 0;       // volume / (L^2 height_top): lower, the top layer's roughness counted as bed
  OrientationOrder order;
};

// Axes of the particles (lab z for a store without orientations: spheres).
template <class T>
std::vector<Vec3<double>> particle_axes(const ParticleStore<T>& p) {
  std::vector<Vec3<double>> axes(p.size(), Vec3<double>{0, 0, 1});
  if (p.oriented())
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Quat<T> q = p.orientation[i];
      axes[i] = rotate(Quat<double>{double(q.w), double(q.x), double(q.y), double(q.z)}, Vec3<double>{0, 0, 1});
    }
  return axes;
}

template <class T>
RodBedMeasures measure_rod_bed(const ParticleStore<T>& p, double box_side_m) {
  RodBedMeasures m;
  const std::vector<Vec3<double>> axes = particle_axes(p);
  double z_sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = double(p.radius[i]), a = p.oriented() ? double(p.half_length[i]) : 0.0, z = double(p.position[i].z);
    m.rod_volume_m3 += capsule_volume(r, a);
    z_sum += z;
    m.height_top_m = std::max(m.height_top_m, z + a * std::abs(axes[i].z) + r);
  }
  m.height_centroid_m = p.size() > 0 ? 2 * z_sum / double(p.size()) : 0;
  const double area = box_side_m * box_side_m;
  m.fraction_centroid = m.height_centroid_m > 0 ? m.rod_volume_m3 / (area * m.height_centroid_m) : 0;
  m.fraction_top = m.height_top_m > 0 ? m.rod_volume_m3 / (area * m.height_top_m) : 0;
  m.order = orientation_order(axes);
  return m;
}

template <class Sim>
std::int64_t wall_contacts(const Sim& sim) {
  std::int64_t c = 0;
  for (const auto& w : sim.walls()) c += w.load.contacts;
  return c;
}

// The scene in sim (a RodSimulation, or a Simulation for AR 1): rods of
// material 0 from place_rods, the box's base and four sides as planes of
// material 1 (the same contact parameters), the domain the fill's height
// plus a rod above it. Returns the fill's height.
template <class Sim>
double build_rod_box(Sim& sim, const RodBoxSpec& s) {
  MaterialPair m;
  m.normal.stiffness_N_m = s.stiffness_N_m;
  m.tangential.stiffness_N_m = 0.825 * s.stiffness_N_m;
  m.damping.restitution = s.restitution;
  m.tangential.sliding_friction = s.friction;
  for (int a = 0; a < 2; ++a)
    for (int b = a; b < 2; ++b) sim.table.set(a, b, m);
  double fill_top_m = 0;
  const std::vector<RodPlacement> rods = place_rods(s, fill_top_m);
  const double L = rod_box_side(s), d = s.diameter_m;
  sim.set_domain({-d, -d, -d}, {L + d, L + d, fill_top_m + s.rod_length_m() + d});
  sim.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  sim.add_wall("x0", PlaneWall<double>{{0, 0, 0}, {1, 0, 0}}, 1);
  sim.add_wall("x1", PlaneWall<double>{{L, 0, 0}, {-1, 0, 0}}, 1);
  sim.add_wall("y0", PlaneWall<double>{{0, 0, 0}, {0, 1, 0}}, 1);
  sim.add_wall("y1", PlaneWall<double>{{0, L, 0}, {0, -1, 0}}, 1);
  for (const RodPlacement& p : rods) {
    if constexpr (requires { sim.add_rod(p.centre, p.centre, p.centre, p.orientation, 1.0, 1.0, 1.0, 0); })
      sim.add_rod(p.centre, {0, 0, 0}, {0, 0, 0}, p.orientation, s.radius_m(), s.half_length_m(), s.density_kg_m3, 0);
    else sim.add_sphere(p.centre, {0, 0, 0}, {0, 0, 0}, s.radius_m(), s.density_kg_m3, 0);
  }
  return fill_top_m;
}

struct RodSettleReport {
  double time_s = 0, ke_per_rod_J = 0;
  bool converged = false;
  bool interrupted = false;  // *stop was set (a signal): not settled, nothing to save
};

// Runs `check_steps` steps at a time until the kinetic energy per rod is
// below ke_per_rod_J, but not before the top of the fill has had 1.2 x its
// free-fall time to land (the rods are at rest at the start), or until
// max_time_s; progress(sim, ke per rod, steps per second) after each check.
template <class Sim>
RodSettleReport settle_rod_box(Sim& sim, double fill_top_m, double ke_per_rod_J, double max_time_s, std::int64_t check_steps,
                               const std::function<void(const Sim&, double, double)>& progress = nullptr,
                               const std::atomic<int>* stop = nullptr) {
  const double t_land = 1.2 * std::sqrt(2 * fill_top_m / 9.81), n = double(sim.particles.size());
  RodSettleReport r;
  for (;;) {
    const auto t0 = std::chrono::steady_clock::now();
    sim.run(check_steps);
    const double rate = double(check_steps) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.ke_per_rod_J = sim.kinetic_energy() / n;
    if (progress) progress(sim, r.ke_per_rod_J, rate);
    if (stop && stop->load() != 0) {
      r.interrupted = true;
      break;
    }
    if (sim.time_s > t_land && r.ke_per_rod_J < ke_per_rod_J) {
      r.converged = true;
      break;
    }
    if (sim.time_s >= max_time_s) break;
  }
  r.time_s = sim.time_s;
  return r;
}

}  // namespace mixstress
