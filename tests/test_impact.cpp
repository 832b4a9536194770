// Normal impacts against the analytic linear spring-dashpot: restitution
// e = exp(-pi zeta / sqrt(1 - zeta^2)), contact time pi / omega_d, and the
// deepest overlap (Simulation::largest_overlap_m) that of the damped
// oscillator.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace mixstress::testing {
namespace {

struct ImpactResult {
  double restitution;
  double contact_time_s;
  double deepest_overlap_m;  // of the positions after each step
};

double omega_d(double kn, double m_eff, double e) {
  const double zeta = damping_ratio_from_restitution(e);
  return std::sqrt(kn / m_eff) * std::sqrt(1 - zeta * zeta);
}

// The deepest overlap of x'' + 2 zeta w0 x' + w0^2 x = 0 from x = 0 at
// speed v: x = v / w_d exp(-gamma t) sin(w_d t), deepest where
// tan(w_d t) = w_d / gamma.
double deepest_overlap(double kn, double m_eff, double e, double v) {
  const double zeta = damping_ratio_from_restitution(e), w0 = std::sqrt(kn / m_eff);
  const double gamma = zeta * w0, wd = omega_d(kn, m_eff, e);
  const double t = std::atan2(wd, gamma) / wd;
  return v / wd * std::exp(-gamma * t) * std::sin(wd * t);
}

// The simulation's own record of its deepest contact against the analytic
// one and against the positions the test saw (the record is of the force
// evaluations, which see the positions after each drift).
void expect_deepest(double recorded_m, const ImpactResult& res, double analytic_m) {
  std::printf("  deepest overlap: recorded %.6g m, seen %.6g m, analytic %.6g m\n", recorded_m, res.deepest_overlap_m, analytic_m);
  EXPECT_NEAR(recorded_m, analytic_m, 0.01 * analytic_m);
  EXPECT_NEAR(recorded_m, res.deepest_overlap_m, 1e-9 * analytic_m);
}

// Contact time from the steps with contact, with the entry and exit
// interpolated linearly in the overlap sign (so the result is not quantised
// to dt).
template <class T, class Sim, class Overlap>
ImpactResult run_impact(Sim& s, Overlap overlap, double v_in, auto v_out_of) {
  s.prepare();
  double t_start = -1, t_end = -1, prev = overlap(s), prev_t = s.time_s, deepest = 0;
  for (int k = 0; k < 200000 && t_end < 0; ++k) {
    s.step();
    const double o = overlap(s);
    deepest = std::max(deepest, o);
    if (t_start < 0 && prev <= 0 && o > 0) t_start = prev_t + (s.time_s - prev_t) * (-prev) / (o - prev);
    if (t_start >= 0 && prev > 0 && o <= 0) t_end = prev_t + (s.time_s - prev_t) * prev / (prev - o);
    prev = o;
    prev_t = s.time_s;
  }
  return {std::abs(v_out_of(s) / v_in), t_end - t_start, deepest};
}

class Impact : public ::testing::TestWithParam<double> {};

TEST_P(Impact, TwoSpheresHeadOn) {
  omp_set_num_threads(1);
  const double e = GetParam(), kn = 1.2e5, r = 1.5e-3, v = 0.5;
  auto s = make_sim<double, SpringDashpot>(pair_params(kn, e), pair_params(kn, e), {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = 0.01;
  s.add_sphere({-r - 1e-4, 0, 0}, {v, 0, 0}, {0, 0, 0}, r, kDensity, 0);
  s.add_sphere({r + 1e-4, 0, 0}, {-v, 0, 0}, {0, 0, 0}, r, kDensity, 0);
  auto overlap = [&](const auto& sim) {
    double x0 = 0, x1 = 0;
    for (std::size_t i = 0; i < 2; ++i) (sim.particles.id[i] == 0 ? x0 : x1) = sim.particles.position[i].x;
    return 2 * r - (x1 - x0);
  };
  auto v_rel = [&](const auto& sim) {
    double v0 = 0, v1 = 0;
    for (std::size_t i = 0; i < 2; ++i) (sim.particles.id[i] == 0 ? v0 : v1) = sim.particles.velocity[i].x;
    return v1 - v0;
  };
  const ImpactResult res = run_impact<double>(s, overlap, 2 * v, v_rel);
  const double m = sphere_mass(r);
  std::printf("two spheres: e = %.5f (target %.2f), t_c = %.5g s (analytic %.5g s)\n", res.restitution, e, res.contact_time_s,
              M_PI / omega_d(kn, m / 2, e));
  EXPECT_NEAR(res.restitution, e, 0.01 * e);
  EXPECT_NEAR(res.contact_time_s, M_PI / omega_d(kn, m / 2, e), 0.02 * M_PI / omega_d(kn, m / 2, e));
  expect_deepest(s.largest_overlap_m, res, deepest_overlap(kn, m / 2, e, 2 * v));
  // Momentum is exchanged exactly.
  EXPECT_NEAR(s.particles.velocity[0].x + s.particles.velocity[1].x, 0.0, 1e-15);
}

TEST_P(Impact, SphereOnPlane) {
  omp_set_num_threads(1);
  const double e = GetParam(), kn = 4.5e5, r = 1.5e-3, v = 1.0;
  auto s = make_sim<double, SpringDashpot>(pair_params(1.2e5, e), pair_params(kn, e), {-0.01, -0.01, -0.001}, {0.01, 0.01, 0.02});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = 0.01;
  s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_sphere({0, 0, r + 1e-4}, {0, 0, -v}, {0, 0, 0}, r, kDensity, 0);
  const ImpactResult res = run_impact<double>(
      s, [&](const auto& sim) { return r - sim.particles.position[0].z; }, v, [](const auto& sim) { return sim.particles.velocity[0].z; });
  const double m = sphere_mass(r), tc = M_PI / omega_d(kn, m, e);
  std::printf("sphere-plane: e = %.5f (target %.2f), t_c = %.5g s (analytic %.5g s)\n", res.restitution, e, res.contact_time_s, tc);
  EXPECT_NEAR(res.restitution, e, 0.01 * e);
  EXPECT_NEAR(res.contact_time_s, tc, 0.02 * tc);
  expect_deepest(s.largest_overlap_m, res, deepest_overlap(kn, m, e, v));
}

INSTANTIATE_TEST_SUITE_P(Restitution, Impact, ::testing::Values(0.42, 0.9));

// Single precision compiles and runs; its restitution is still close.
TEST(ImpactFloat, SphereOnPlane) {
  omp_set_num_threads(1);
  const double e = 0.42, kn = 4.5e5, r = 1.5e-3, v = 1.0;
  auto s = make_sim<float, SpringDashpot>(pair_params(1.2e5, e), pair_params(kn, e), {-0.01, -0.01, -0.001}, {0.01, 0.01, 0.02});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = 0.01;
  s.add_wall("base", PlaneWall<float>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_sphere({0, 0, r + 1e-4}, {0, 0, -v}, {0, 0, 0}, r, kDensity, 0);
  const ImpactResult res = run_impact<float>(
      s, [&](const auto& sim) { return r - double(sim.particles.position[0].z); }, v,
      [](const auto& sim) { return double(sim.particles.velocity[0].z); });
  EXPECT_NEAR(res.restitution, e, 0.02 * e);
}

}  // namespace
}  // namespace mixstress::testing
