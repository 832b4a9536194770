// Conservation laws: momentum in particle-particle collisions (exact, since
// each pair force is computed once and applied with opposite signs), angular
// momentum, and energy of an elastic frictionless gas in a box.
#include <gtest/gtest.h>

#include "host/random.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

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

template <class Sim>
Vec3<double> momentum(const Sim& s) {
  Vec3<double> p{0, 0, 0};
  for (std::size_t i = 0; i < s.particles.size(); ++i) p += (1 / s.particles.inv_mass[i]) * s.particles.velocity[i];
  return p;
}
template <class Sim>
Vec3<double> angular_momentum(const Sim& s) {
  Vec3<double> l{0, 0, 0};
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    l += (1 / s.particles.inv_mass[i]) * cross(s.particles.position[i], s.particles.velocity[i]) +
         (1 / s.particles.inv_inertia[i]) * s.particles.angular_velocity[i];
  return l;
}

TEST(Conservation, MomentumInParticleCollisionsWithFrictionAndRolling) {
  omp_set_num_threads(2);
  // No walls and no gravity: a dense cloud in a large domain.
  auto s = make_sim<double, SpringDashpotFrictionRolling>(pair_params(1.2e5, 0.42, 0.5, 0.1), pair_params(1.2e5, 0.42),
                                                          {-0.05, -0.05, -0.05}, {0.07, 0.07, 0.07});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  fill_gas(s, 300, 0.015, 1.0, 7, true);
  s.prepare();
  const Vec3<double> p0 = momentum(s), l0 = angular_momentum(s);
  double p_scale = 0, contacts = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) p_scale += norm(s.particles.velocity[i]) / s.particles.inv_mass[i];
  for (int k = 0; k < 20000; ++k) {
    s.step();
    contacts += double(s.pair_contacts);
  }
  const Vec3<double> dp = momentum(s) - p0, dl = angular_momentum(s) - l0;
  std::printf("contact-steps %.0f; |dp| / sum|p| = %.3g, |dL| / |L0| = %.3g\n", contacts, norm(dp) / p_scale, norm(dl) / norm(l0));
  EXPECT_GT(contacts, 1000);  // the cloud did collide
  EXPECT_LT(norm(dp) / p_scale, 1e-13);
  EXPECT_LT(norm(dl) / norm(l0), 1e-6);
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

TEST(Conservation, EnergyOfElasticFrictionlessGasOver1e5Steps) {
  omp_set_num_threads(2);
  const double box = 0.02, kn = 1.2e5, knw = 4.5e5;
  auto s = make_sim<double, ElasticSpring>(pair_params(kn, 1.0), pair_params(knw, 1.0), {-0.001, -0.001, -0.001},
                                           {box + 0.001, box + 0.001, box + 0.001});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = 0.02;
  add_box_walls(s, box);
  fill_gas(s, 200, box, 1.0, 11, false);
  s.prepare();
  const double e0 = s.kinetic_energy() + potential_energy(s, kn, knw, box);
  double worst = 0, contacts = 0;
  for (int k = 1; k <= 100000; ++k) {
    s.step();
    contacts += double(s.pair_contacts + s.wall_contacts());
    if (k % 1000 == 0) worst = std::max(worst, std::abs(s.kinetic_energy() + potential_energy(s, kn, knw, box) - e0) / e0);
  }
  std::printf("contact-steps %.0f, largest relative energy error %.3g\n", contacts, worst);
  EXPECT_GT(contacts, 10000);
  EXPECT_LT(worst, 1e-4);
}

}  // namespace
}  // namespace mixstress::testing
