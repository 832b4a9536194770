#pragma once
// Small scenes shared by the physics tests.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "host/random.hpp"
#include "host/simulation.hpp"

namespace mixstress::testing {

inline constexpr double kDensity = 1300;  // kg/m^3, paracetamol

// Same size and the same bits (for the determinism and restart tests).
template <class V>
bool same_bits(const V& a, const V& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

// The message of the exception of type E that f throws ("" and a test
// failure if it throws none).
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return {};
}

// The largest |a[k] - b[k]| over the first n entries as a fraction of b's
// RMS over all of it (b's RMS in *rms): how closely one run's series
// follows another's at first, against the series' own scale (a few
// entries' own RMS can be near zero).
inline double first_difference_over_rms(const std::vector<double>& a, const std::vector<double>& b, std::size_t n, double* rms = nullptr) {
  double sum = 0, worst = 0;
  for (double x : b) sum += x * x / double(b.size());
  const double scale = std::sqrt(sum);
  for (std::size_t k = 0; k < n; ++k) worst = std::max(worst, std::abs(a[k] - b[k]) / scale);
  if (rms) *rms = scale;
  return worst;
}

inline double sphere_mass(double r) { return kDensity * 4.0 / 3.0 * M_PI * r * r * r; }

inline MaterialPair pair_params(double kn, double e, double mu = 0, double mu_r = 0, double kt_ratio = 0.825) {
  MaterialPair m;
  m.normal.stiffness_N_m = kn;
  m.tangential.stiffness_N_m = kn * kt_ratio;
  m.damping.restitution = e;
  m.tangential.sliding_friction = mu;
  m.rolling.rolling_friction = mu_r;
  return m;
}

// One particle material (0) and one wall material (1), same parameters
// (any model's whose slots fit Model's: ContactModel::take).
template <class T, class Model, class P>
Simulation<T, Model> make_sim(const P& pp, const P& pw, Vec3<double> lo, Vec3<double> hi) {
  Simulation<T, Model> s(2);
  s.set_material_name(0, "particle");
  s.set_material_name(1, "wall");
  s.table.set(0, 0, pp);
  s.table.set(0, 1, pw);
  s.table.set(1, 1, pw);
  s.set_domain(lo, hi);
  return s;
}

// A sphere (particle 0, radius r) sliding without spin on a plane under
// gravity g with friction mu reaches rolling after 2 v0 / (7 mu g), at 5/7
// v0 (to 1 % in time, 0.2 % of v0 in speed); `law` names it in the line.
template <class Sim>
void expect_rolling_at_five_sevenths(Sim& s, double v0, double mu, double r, double g, const char* law) {
  const double t_roll = 2 * v0 / (7 * mu * g);
  double t_found = -1;
  while (s.time_s < 2 * t_roll) {
    s.step();
    const double slip = s.particles.velocity[0].x - s.particles.angular_velocity[0].y * r;
    if (t_found < 0 && slip < 1e-3 * v0) t_found = s.time_s;
  }
  std::printf("%s: rolling from t = %.5f s (closed form %.5f s) at v = %.6f m/s (5/7 v0 = %.6f m/s)\n", law, t_found, t_roll,
              s.particles.velocity[0].x, 5.0 / 7 * v0);
  EXPECT_NEAR(t_found, t_roll, 0.01 * t_roll);
  EXPECT_NEAR(s.particles.velocity[0].x, 5.0 / 7 * v0, 0.002 * v0);
  EXPECT_NEAR(s.particles.angular_velocity[0].y * r, 5.0 / 7 * v0, 0.002 * v0);
}

// The six faces of the cube [0, box]^3 as plane walls of material 1.
template <class Sim>
void add_box_walls(Sim& s, double box) {
  s.add_wall("x-", PlaneWall<double>{{0, 0, 0}, {1, 0, 0}}, 1);
  s.add_wall("x+", PlaneWall<double>{{box, 0, 0}, {-1, 0, 0}}, 1);
  s.add_wall("y-", PlaneWall<double>{{0, 0, 0}, {0, 1, 0}}, 1);
  s.add_wall("y+", PlaneWall<double>{{0, box, 0}, {0, -1, 0}}, 1);
  s.add_wall("z-", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_wall("z+", PlaneWall<double>{{0, 0, box}, {0, 0, -1}}, 1);
}

// A gas of fast spheres (lattice start, random velocities up to 2 m/s per
// axis, no gravity) in a closed box of fixed plane walls: only the
// particles' travel triggers the lists' rebuilds. Without the spheres
// (fill = false): the scene to load a saved gas into.
template <class Model>
Simulation<double, Model> gas_box(bool fill = true, double box = 0.015, double skin = 0.1e-3, std::uint64_t seed = 5) {
  auto s = make_sim<double, Model>(pair_params(1.2e5, 0.9), pair_params(4.5e5, 0.9), {-0.001, -0.001, -0.001},
                                   {box + 0.001, box + 0.001, box + 0.001});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().skin_m = skin;
  add_box_walls(s, box);
  if (!fill) return s;
  SplitMix64 rng(seed);
  const double spacing = 1.5e-3;
  for (double x = spacing / 2; x < box; x += spacing)
    for (double y = spacing / 2; y < box; y += spacing)
      for (double z = spacing / 2; z < box; z += spacing)
        s.add_sphere({x, y, z}, {rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)}, {0, 0, 0}, rng.uniform(0.5e-3, 0.7e-3),
                     kDensity, 0);
  return s;
}

}  // namespace mixstress::testing
