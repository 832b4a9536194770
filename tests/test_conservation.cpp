// Conservation laws: momentum in particle-particle collisions (exact, since
// each pair force is computed once and applied with opposite signs), angular
// momentum, and energy of an elastic frictionless gas in a box.
#include <gtest/gtest.h>

#include "elastic_gas.hpp"

namespace mixstress::testing {
namespace {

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
