// A rod under the Hertz-Mindlin law: dropped end-first on a plane it
// strikes with the sphere of its end cap, on its axis, so the impact is
// Hertz's sphere on a plane with the rod's whole mass: the contact time and
// the peak force against the closed forms (undamped), and the restitution
// of the LIGGGHTS damping as the spheres measure it (test_hertz).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "host/rod_simulation.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

const ElasticMaterial kSoft{1e8, 0.3}, kSteel{2e11, 0.3};

HertzMindlin::Params hertz(double e) {
  HertzMindlin::Params p;
  p.normal.i = kSoft;
  p.normal.j = kSteel;
  p.normal.reference_impact_velocity_m_s = 1;
  p.damping.restitution = e;
  return p;
}

struct Impact {
  double contact_time_s = 0, peak_force_N = 0, restitution = 0, mass_kg = 0;
};

Impact drop_end_first(double e, double v0) {
  const double r = 1.5e-3, a = 4.5e-3;
  RodSimulation<double, HertzMindlin> s(2);
  s.table.set(0, 0, hertz(e));
  s.table.set(0, 1, hertz(e));
  s.table.set(1, 1, hertz(e));
  s.set_domain({-0.01, -0.01, -0.01}, {0.01, 0.01, 0.03});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = 0.005;
  s.add_wall("floor", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_rod({0, 0, a + r + 1e-6}, {0, 0, -v0}, {0, 0, 0}, identity_quat<double>(), r, a, kDensity, 0);
  s.prepare();
  Impact out;
  out.mass_kg = 1 / s.particles.inv_mass[0];
  std::int64_t steps_in_contact = 0;
  bool touched = false;
  for (int k = 0; k < 1000000; ++k) {
    s.step();
    const WallLoad<double> load = s.walls()[0].load;
    if (load.contacts > 0) {
      touched = true;
      ++steps_in_contact;
      out.peak_force_N = std::max(out.peak_force_N, -load.force.z);
    } else if (touched) {
      break;
    }
  }
  out.contact_time_s = double(steps_in_contact) * s.dt();
  out.restitution = s.particles.velocity[0].z / v0;
  return out;
}

TEST(RodHertz, EndFirstImpactIsHertzSphereOnAPlane) {
  omp_set_num_threads(1);
  const double v0 = 0.5, r = 1.5e-3;
  const Impact elastic = drop_end_first(1.0, v0);
  const double e_star = 1 / ((1 - 0.09) / kSoft.youngs_modulus_Pa + (1 - 0.09) / kSteel.youngs_modulus_Pa);
  const double m = elastic.mass_kg;
  const double delta_max = std::pow(15 * m * v0 * v0 / (16 * e_star * std::sqrt(r)), 0.4);
  const double peak = 4.0 / 3.0 * e_star * std::sqrt(r) * std::pow(delta_max, 1.5);
  const double t_c = 2.868 * std::pow(m * m / (r * e_star * e_star * v0), 0.2);
  std::printf("end-first Hertz impact: t_c %.6g s (closed form %.6g), peak force %.6g N (%.6g), e %.6f\n", elastic.contact_time_s, t_c,
              elastic.peak_force_N, peak, elastic.restitution);
  // The step is t_c / 200: the contact time to one step and a little.
  EXPECT_NEAR(elastic.contact_time_s, t_c, 7e-3 * t_c);
  EXPECT_NEAR(elastic.peak_force_N, peak, 1e-3 * peak);
  EXPECT_NEAR(elastic.restitution, 1.0, 1e-3);
  const Impact damped = drop_end_first(0.42, v0);
  std::printf("end-first Hertz impact, e = 0.42: %.6f\n", damped.restitution);
  EXPECT_NEAR(damped.restitution, 0.42, 0.01 * 0.42);
}

}  // namespace
}  // namespace mixstress::testing
