#pragma once
// The elastic frictionless gas of the energy tests (test_conservation,
// test_energy_drift): spheres at random places and speeds in a closed box,
// and the springs' stored energy to add to the kinetic.
#include <vector>

#include "host/random.hpp"
#include "test_support.hpp"

namespace mixstress::testing {

// n spheres of radius 0.8..1.2 mm at random non-overlapping places in a cube
// of side `box`, with random velocities of magnitude up to v.
template <class Sim>
void fill_gas(Sim& s, int n, double box, double v, std::uint64_t seed, bool spin) {
  SplitMix64 rng(seed);
  std::vector<Vec3<double>> xs;
  std::vector<double> rs;
  while (static_cast<int>(xs.size()) < n) {
    const double r = rng.uniform(0.8e-3, 1.2e-3);
    const Vec3<double> x{rng.uniform(r, box - r), rng.uniform(r, box - r), rng.uniform(r, box - r)};
    bool free = true;
    for (std::size_t k = 0; k < xs.size() && free; ++k) free = norm(x - xs[k]) > r + rs[k];
    if (!free) continue;
    xs.push_back(x);
    rs.push_back(r);
    const Vec3<double> u{rng.uniform(-v, v), rng.uniform(-v, v), rng.uniform(-v, v)};
    const Vec3<double> w =
        spin ? Vec3<double>{rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(-300, 300)} : Vec3<double>{0, 0, 0};
    s.add_sphere(x, u, w, r, kDensity, 0);
  }
}

// Elastic spring energy of the gas: pairs and the six box planes.
template <class Sim>
double potential_energy(const Sim& s, double kn_pp, double kn_pw, double box) {
  double e = 0;
  const auto& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double ov = p.radius[i] + p.radius[j] - norm(p.position[i] - p.position[j]);
      if (ov > 0) e += 0.5 * kn_pp * ov * ov;
    }
    const double r = p.radius[i];
    for (double c : {p.position[i].x, p.position[i].y, p.position[i].z}) {
      const double lo = r - c, hi = c + r - box;
      if (lo > 0) e += 0.5 * kn_pw * lo * lo;
      if (hi > 0) e += 0.5 * kn_pw * hi * hi;
    }
  }
  return e;
}

}  // namespace mixstress::testing
