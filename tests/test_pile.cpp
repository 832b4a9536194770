// A settled pile in a frictionless cylinder on a frictional base: the base
// carries the whole weight.
#include <gtest/gtest.h>

#include "host/random.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

TEST(StaticPile, BaseForceEqualsWeight) {
  omp_set_num_threads(2);
  const double R = 0.008;
  Simulation<double, SpringDashpotFrictionRolling> s(3);
  s.set_material_name(0, "particle");
  s.set_material_name(1, "base");
  s.set_material_name(2, "side wall");
  s.table.set(0, 0, pair_params(1.2e5, 0.42, 0.5, 0.1));
  s.table.set(0, 1, pair_params(4.5e5, 0.42, 0.5, 0.1));
  s.table.set(0, 2, pair_params(4.5e5, 0.42, 0.0, 0.0));  // frictionless side wall: no Janssen effect
  for (int a = 1; a < 3; ++a)
    for (int b = a; b < 3; ++b) s.table.set(a, b, pair_params(4.5e5, 0.42));
  s.set_domain({-R - 0.001, -R - 0.001, -0.001}, {R + 0.001, R + 0.001, 0.05});
  s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_wall("side", CylinderInsideWall<double>{R}, 2);
  SplitMix64 rng(5);
  double weight = 0;
  const double spacing = 2.3e-3;
  for (int layer = 0; layer < 8; ++layer)
    for (double x = -R + spacing; x < R - spacing / 2; x += spacing)
      for (double y = -R + spacing; y < R - spacing / 2; y += spacing) {
        if (std::hypot(x, y) > R - spacing / 2) continue;
        const double r = rng.uniform(0.9e-3, 1.1e-3);
        s.add_sphere({x + rng.uniform(-1e-4, 1e-4), y + rng.uniform(-1e-4, 1e-4), spacing * (layer + 0.5)}, {0, 0, 0}, {0, 0, 0}, r,
                     kDensity, 0);
        weight += sphere_mass(r) * 9.81;
      }
  s.edit_settings().dt_fraction_of_contact_time = 0.1;  // a static pile needs no finer step
  s.prepare();
  s.run(static_cast<std::int64_t>(0.2 / s.dt()));
  // Contact stress sums (Love-Weber, per particle sum_c f (x) l): summed over a
  // static assembly, internal contacts cancel except for their lever arms, and
  // sum_i sum_c f_z l_z = sum_base f_z z_c - sum_i F_z,i z_i, with z_c ~ 0 on
  // the base and F_z,i = m_i g for a particle at rest: the total is
  // -(sum_i m_i g z_i), the weight's moment. A particle still rattling breaks
  // this at an instant (one settled pile had a particle at 1.3 g: 3.4 % off),
  // so both sides are averaged over sampling steps, like the base force.
  double fz = 0, szz = 0, moment = 0, antisym = 0, scale = 0;
  const int samples = 2000, stress_every = 10;
  for (int k = 0; k < samples; ++k) {
    const bool record = k % stress_every == 0;
    s.step({.record_stress = record});
    fz += s.walls()[0].load.force.z;
    if (!record) continue;
    for (std::size_t i = 0; i < s.particles.size(); ++i) {
      const auto& t = s.contact_stress[i].m;
      szz += t[8];
      antisym += std::abs(t[1] - t[3]) + std::abs(t[2] - t[6]) + std::abs(t[5] - t[7]);
      scale += std::abs(t[0]) + std::abs(t[4]) + std::abs(t[8]);
      moment += 9.81 / s.particles.inv_mass[i] * s.particles.position[i].z;
    }
  }
  fz /= samples;
  szz /= samples / stress_every;
  moment /= samples / stress_every;
  std::printf("%zu particles, weight %.6g N, base force %.6g N, side wall z-force %.3g N, KE %.3g J\n", s.particles.size(), weight, -fz,
              s.walls()[1].load.force.z, s.kinetic_energy());
  // The load on the base points down (the particles push on it).
  EXPECT_NEAR(-fz, weight, 0.01 * weight);
  std::printf("sum of sigma_zz %.6g N m, -sum m g z %.6g N m, antisymmetric/diagonal %.2g (means over %d sampling steps)\n", szz, -moment,
              antisym / scale, samples / stress_every);
  EXPECT_NEAR(szz, -moment, 0.01 * moment);
  // (The antisymmetric part is not zero: rolling resistance torques balance
  // part of sum l x f; printed for the record.)
}

}  // namespace
}  // namespace mixstress::testing
