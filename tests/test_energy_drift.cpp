// The energy of an elastic frictionless gas over 1e6 steps (issue 25's
// stability map, docs/stability.md): velocity Verlet is symplectic for the
// smooth part of the motion, but a contact begins and ends inside a step,
// and what that costs each collision depends on dt/t_c. Measured: at 0.02
// the error wanders within 6e-5 with no trend; at 0.05 (the engine's
// default fraction) it drifts down, to -1.6e-3 after 1e6 steps; at the
// refusal limit 0.2 it drifts up, to +0.15 (1.6 s simulated, 2.4e5
// collisions). A dissipative bed hides this in its damping; an elastic
// scene wants 0.02.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <vector>

#include "elastic_gas.hpp"

namespace mixstress::testing {
namespace {

// The gas of test_conservation (200 spheres, 1 m/s, a 2 cm box) run for
// `steps` at dt/t_c = fraction; the relative energy error every 1e5 steps.
std::vector<double> energy_errors(double fraction, int steps) {
  const double box = 0.02, kn = 1.2e5, knw = 4.5e5;
  auto s = make_sim<double, ElasticSpring>(pair_params(kn, 1.0), pair_params(knw, 1.0), {-0.001, -0.001, -0.001},
                                           {box + 0.001, box + 0.001, box + 0.001});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = fraction;
  add_box_walls(s, box);
  fill_gas(s, 200, box, 1.0, 11, false);
  s.prepare();
  const double e0 = s.kinetic_energy() + potential_energy(s, kn, knw, box);
  std::vector<double> errors;
  double contacts = 0;
  for (int k = 1; k <= steps; ++k) {
    s.step();
    contacts += double(s.pair_contacts + s.wall_contacts());
    if (k % 100000 == 0) errors.push_back((s.kinetic_energy() + potential_energy(s, kn, knw, box) - e0) / e0);
  }
  std::printf("dt/t_c %.2f: %.3g contact-steps, %.3g s simulated; relative energy error per 1e5 steps:", fraction, contacts, s.time_s);
  for (double e : errors) std::printf(" %.2e", e);
  std::printf("\n");
  return errors;
}

TEST(EnergyDrift, ElasticGasOver1e6Steps) {
  omp_set_num_threads(1);
  const auto largest = [](const std::vector<double>& e) {
    double m = 0;
    for (double x : e) m = std::max(m, std::abs(x));
    return m;
  };
  const std::vector<double> fine = energy_errors(0.02, 1000000);
  ASSERT_EQ(fine.size(), 10u);
  EXPECT_LT(largest(fine), 2e-4);
  EXPECT_LT(largest(energy_errors(0.05, 1000000)), 5e-3);
  EXPECT_LT(largest(energy_errors(0.2, 1000000)), 0.5);
}

}  // namespace
}  // namespace mixstress::testing
