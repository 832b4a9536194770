// The rods' point loads recorded from the engine (host/rod_point_loads.hpp)
// and the internal loads sampled from them (host/rod_stress_sampler.hpp):
// the recorded loads are the force pass's (each rod's sums), a rod lying on
// a plane is a beam on two supports under its own weight, and the samples
// of a poured bed are the same bits on one and two threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "host/rod_box.hpp"
#include "host/rod_simulation.hpp"
#include "host/rod_stress_sampler.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

using Model = SpringDashpotFriction;
using Rods = RodSimulation<double, Model>;

RodBoxSpec poured_spec() {
  RodBoxSpec s;
  s.rods = 150;
  s.aspect_ratio = 3;
  s.diameter_m = 3e-3;
  return s;
}

// In a bed being poured (rods on rods and on the walls), every rod's
// recorded point loads sum to the force and torque the force pass gave it
// (to 1e-12 of the largest force and torque).
TEST(RodStressSampling, RecordedLoadsSumToTheForcePass) {
  omp_set_num_threads(1);
  Rods sim(2);
  build_rod_box(sim, poured_spec());
  while (sim.time_s < 0.1) sim.step();
  RodPointLoads<double> rec;
  sim.step(&rec);
  double f_max = 0, t_max = 0, f_err = 0, t_err = 0;
  std::int64_t touching_rods = 0;
  for (std::size_t i = 0; i < sim.particles.size(); ++i) {
    Vec3<double> f{0, 0, 0}, t{0, 0, 0};
    for (std::int64_t k = 0; k < rec.count(std::int64_t(i)); ++k) {
      const RodPointLoad<double>& l = rec.of(std::int64_t(i))[k];
      f += l.force_N;
      t += cross(l.arm_m, l.force_N) + l.couple_Nm;
    }
    touching_rods += rec.count(std::int64_t(i)) > 0;
    f_max = std::max(f_max, norm(sim.particles.force[i]));
    t_max = std::max(t_max, norm(sim.particles.torque[i]));
    f_err = std::max(f_err, norm(f - sim.particles.force[i]));
    t_err = std::max(t_err, norm(t - sim.particles.torque[i]));
  }
  std::printf(
      "at %.3g s (%lld steps): %zu rods, %lld touching, %zu point loads; largest |F| %.3g N, |T| %.3g N m; sum errors %.3g N, %.3g N m\n",
      sim.time_s, (long long)sim.step_count, sim.particles.size(), (long long)touching_rods, rec.loads.size(), f_max, t_max, f_err, t_err);
  EXPECT_GT(touching_rods, 100);
  EXPECT_GT(f_max, 0);
  EXPECT_LE(f_err, 1e-12 * f_max);
  EXPECT_LE(t_err, 1e-12 * t_max);
}

// A rod lying on a plane rests on the points under its caps' centres
// (s = +-a), each carrying W/2: the bending moment at the centre-plane is
// W a / 2 less the moment of the half rod's weight about it (its cylinder
// lambda g a^2 / 2, its cap m_cap g (a + 3r/8)), with no axial force or
// twist; the profile is symmetric about the centre-plane. Once settled
// (|omega| at rounding level), to 1e-6 of W a.
TEST(RodStressSampling, RodOnAPlaneIsABeamUnderItsOwnWeight) {
  omp_set_num_threads(1);
  const double r = 1e-3, a = 3e-3, g = 9.81;
  Rods s(2);
  s.table.set(0, 0, pair_params(1e4, 0.3, 0.5));
  s.table.set(0, 1, pair_params(1e4, 0.3, 0.5));
  s.table.set(1, 1, pair_params(1e4, 0.3, 0.5));
  s.set_domain({-0.01, -0.01, -0.002}, {0.01, 0.01, 0.01});
  s.add_wall("floor", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_rod({0, 0, r - 1e-7}, {0, 0, 0}, {0, 0, 0}, Quat<double>{std::sqrt(0.5), 0, std::sqrt(0.5), 0}, r, a, kDensity, 0);
  while (s.time_s < 0.02) s.step();
  RodPointLoads<double> rec;
  s.step(&rec);
  RodStressSampler sampler;
  sampler.sample(s.particles, rec, Vec3<double>{0, 0, -g}, s.time_s);
  const double m = 1 / s.particles.inv_mass[0], W = m * g;
  const double lambda = kDensity * M_PI * r * r, m_cap = kDensity * 2.0 / 3.0 * M_PI * r * r * r;
  const double M_centre = W * a / 2 - (lambda * g * a * a / 2 + m_cap * g * (a + 3 * r / 8));
  const std::size_t mid = 10;
  std::printf("rod on a plane: %lld points; centre-plane |M_b| %.9g N m (expected %.9g), N %.3g N, |T| %.3g N m\n", (long long)rec.count(0),
              sampler.mean(sampler.bending_sum_Nm, mid), M_centre, sampler.mean(sampler.axial_sum_N, mid),
              sampler.mean(sampler.twist_sum_Nm, mid));
  ASSERT_EQ(rec.count(0), 2);
  EXPECT_NEAR(sampler.mean(sampler.bending_sum_Nm, mid), M_centre, 1e-6 * W * a);
  EXPECT_NEAR(sampler.mean(sampler.axial_sum_N, mid), 0, 1e-6 * W);
  EXPECT_NEAR(sampler.mean(sampler.twist_sum_Nm, mid), 0, 1e-6 * W * a);
  for (std::size_t j = 0; j < 10; ++j) {
    EXPECT_NEAR(sampler.mean(sampler.bending_sum_Nm, j), sampler.mean(sampler.bending_sum_Nm, 20 - j), 1e-6 * W * a) << j;
    EXPECT_NEAR(sampler.mean(sampler.shear_sum_N, j), sampler.mean(sampler.shear_sum_N, 20 - j), 1e-6 * W) << j;
  }
  ASSERT_EQ(sampler.peaks.size(), 1u);
  EXPECT_EQ(sampler.peaks[0].section, 10);
}

// A bed being poured, sampled every 50 steps on one and on two threads:
// the same peaks and profile sums to the bit.
TEST(RodStressSampling, SamplesAreTheSameBitsOnOneAndTwoThreads) {
  std::vector<RodStressSampler> runs;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Rods sim(2);
    build_rod_box(sim, poured_spec());
    RodStressSampler sampler;
    RodPointLoads<double> rec;
    for (int k = 1; sim.time_s < 0.1; ++k) {
      const bool due = k % 50 == 0;
      sim.step(due ? &rec : nullptr);
      if (due) sampler.sample(sim.particles, rec, sim.settings().gravity_m_s2, sim.time_s);
    }
    runs.push_back(std::move(sampler));
  }
  omp_set_num_threads(1);
  ASSERT_EQ(runs[0].peaks.size(), runs[1].peaks.size());
  double largest = 0;
  for (std::size_t k = 0; k < runs[0].peaks.size(); ++k) {
    largest = std::max(largest, runs[0].peaks[k].stress_Pa);
    EXPECT_EQ(runs[0].peaks[k].stress_Pa, runs[1].peaks[k].stress_Pa) << k;
    EXPECT_EQ(runs[0].peaks[k].rod_id, runs[1].peaks[k].rod_id) << k;
  }
  std::printf("%lld rod-samples, largest max abs principal stress %.4g Pa\n", (long long)runs[0].rod_samples, largest);
  EXPECT_GT(largest, 0);
  EXPECT_TRUE(same_bits(runs[0].stress_sum_Pa, runs[1].stress_sum_Pa));
  EXPECT_TRUE(same_bits(runs[0].bending_sum_Nm, runs[1].bending_sum_Nm));
}

}  // namespace
}  // namespace mixstress::testing
