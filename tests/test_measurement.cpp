// Measurement cells, stresses, strain rates and attrition against closed
// forms on synthetic particle data (spec sections 4-5).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "host/measurement.hpp"
#include "host/random.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

// Synthetic particles: positions, velocities, unit masses, contact stresses.
struct Cloud {
  std::vector<Vec3<double>> x, v;
  std::vector<double> inv_mass;
  std::vector<Mat3<double>> stress;
  std::vector<StressAlternatives<double>> alternatives;
  void add(Vec3<double> p, Vec3<double> vel, Mat3<double> s = {}, double mass = 1, StressAlternatives<double> a = {}) {
    x.push_back(p);
    v.push_back(vel);
    inv_mass.push_back(1 / mass);
    stress.push_back(s);
    alternatives.push_back(a);
  }
  void sample_into(MeasurementRecorder& rec, double angle) const {
    rec.sample(angle, CellInputs<double>{std::int64_t(x.size()), x.data(), v.data(), inv_mass.data(), stress.data(), alternatives.data()});
  }
};

Vec3<double> cyl(double r, double theta, double z) { return {r * std::cos(theta), r * std::sin(theta), z}; }

TEST(MeasurementCells, AssignmentAtEdgesAxisAndWall) {
  const double R = 0.047, H = 0.05, half = 12.5 * M_PI / 180, centre = 30 * M_PI / 180;
  const SectorCells cells = SectorCells::make(2 * half, centre, 3, R, H);
  const double tiny = 1e-9;
  // Angle: [-half, +half) about the centre line.
  EXPECT_EQ(cells.cell_of(0.01 * std::cos(centre), 0.01 * std::sin(centre), 0.001), 0);
  EXPECT_EQ(cells.cell_of(cyl(0.01, centre - half + tiny, 0.001).x, cyl(0.01, centre - half + tiny, 0.001).y, 0.001), 0);
  EXPECT_EQ(cells.cell_of(cyl(0.01, centre - half - tiny, 0.001).x, cyl(0.01, centre - half - tiny, 0.001).y, 0.001), -1);
  EXPECT_EQ(cells.cell_of(cyl(0.01, centre + half - tiny, 0.001).x, cyl(0.01, centre + half - tiny, 0.001).y, 0.001), 0);
  EXPECT_EQ(cells.cell_of(cyl(0.01, centre + half + tiny, 0.001).x, cyl(0.01, centre + half + tiny, 0.001).y, 0.001), -1);
  // The opposite direction is outside even though |tan| would match.
  EXPECT_EQ(cells.cell_of(-0.01 * std::cos(centre), -0.01 * std::sin(centre), 0.001), -1);
  // Axis: inner column of every sector.
  EXPECT_EQ(cells.cell_of(0, 0, 0.001), 0);
  EXPECT_EQ(cells.cell_of(0, 0, 0.049), 6);
  // Radial edges r_i = R sqrt(i/3); r = R is the outer cell, beyond is out.
  for (int i = 1; i < 3; ++i) {
    const double ri = R * std::sqrt(i / 3.0);
    EXPECT_EQ(cells.cell_of(cyl(ri * (1 - 1e-9), centre, 0.001).x, cyl(ri * (1 - 1e-9), centre, 0.001).y, 0.001), i - 1);
    EXPECT_EQ(cells.cell_of(cyl(ri * (1 + 1e-9), centre, 0.001).x, cyl(ri * (1 + 1e-9), centre, 0.001).y, 0.001), i);
  }
  EXPECT_EQ(cells.cell_of(R * std::cos(centre), R * std::sin(centre), 0.001), 2);
  EXPECT_EQ(cells.cell_of(R * 1.000001 * std::cos(centre), R * 1.000001 * std::sin(centre), 0.001), -1);
  // Heights: z = 0 bottom row, z = H top row, outside beyond; numbering row by row.
  const Vec3<double> p = cyl(0.04, centre, 0);
  EXPECT_EQ(cells.cell_of(p.x, p.y, 0.0), 2);
  EXPECT_EQ(cells.cell_of(p.x, p.y, H / 3 + 1e-9), 5);
  EXPECT_EQ(cells.cell_of(p.x, p.y, H), 8);
  EXPECT_EQ(cells.cell_of(p.x, p.y, H + 1e-9), -1);
  EXPECT_EQ(cells.cell_of(p.x, p.y, -1e-9), -1);
}

// Isotropic contact forces (pairs of opposite contacts along an orthonormal
// triad, any orientation): tau_D = sqrt(J2) = 0 to round-off, in any basis;
// a uniaxial radial stress appears as sigma_rr in the cell's basis.
TEST(MeasurementCells, IsotropicForcesHaveNoDeviatoricStress) {
  const double centre = 40 * M_PI / 180;
  MeasurementRecorder rec({{25, 40, 2, 0.047, 0.05}}, 5);
  rec.start(0);
  Cloud cloud;
  SplitMix64 rng(7);
  const double F = 2.5, a = 0.0015;
  for (int k = 0; k < 200; ++k) {
    // A random rotation of the triad per particle (Gram-Schmidt).
    Vec3<double> e1{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5};
    e1 = e1 * (1 / std::sqrt(dot(e1, e1)));
    Vec3<double> t{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5};
    Vec3<double> e2 = t - e1 * dot(t, e1);
    e2 = e2 * (1 / std::sqrt(dot(e2, e2)));
    const Vec3<double> e3 = cross(e1, e2);
    Mat3<double> s{};
    for (const auto& e : {e1, e2, e3})
      for (double sign : {1.0, -1.0}) add_outer(s, e * (-sign * F), e * (sign * a));  // compressive: f = -F n, l = a n
    cloud.add(cyl(0.005 + 0.04 * rng.uniform(), centre + 0.2 * (rng.uniform() - 0.5), 0.05 * rng.uniform()), {0, 0, 0}, s);
  }
  cloud.sample_into(rec, centre + 0.01);  // blade 1's tip just past the centre line: interval 0
  const SystemResult r = analyse(rec, 0, 1.0, AttritionLaw{});
  const double pressure = 6 * F * a * 50 / r.system.cell_volume_m3();  // order of the cell's mean stress
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(r.empty[c], 0);
    EXPECT_LT(r.tau_D_Pa[c], 1e-13 * pressure);
    EXPECT_LT(r.sqrt_J2_Pa[c], 1e-13 * pressure);
  }
  // Uniaxial along e_r at the sector centre: sigma_rr only, tau_D = |s| / sqrt(3).
  Mat3<double> uni{};
  const Vec3<double> er{std::cos(centre), std::sin(centre), 0};
  add_outer(uni, er * (-F), er * a);
  const Mat3<double> c = to_cylindrical(uni, std::cos(centre), std::sin(centre));
  EXPECT_NEAR(c.m[0], -F * a, 1e-15);
  for (int q = 1; q < 9; ++q) EXPECT_NEAR(c.m[q], 0, 1e-15);
  EXPECT_NEAR(tau_deviatoric_diagonal(c), F * a / std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(sqrt_j2(c), F * a / std::sqrt(3.0), 1e-15);
}

// One particle ring per cell at the given (r, z): the cell's velocity sits at
// a known point, so the stencil's closed form can be checked.
// uneven: the point moves with the cell's row and column (rows then have no
// common radius), else every cell of an annulus shares its radius and every
// cell of a layer its height.
std::vector<double> gamma_dot_of(int n, const std::function<double(double, double)>& v_theta, std::vector<double>* r_at = nullptr,
                                 std::vector<double>* z_at = nullptr, bool uneven = false) {
  const double R = 0.047, H = 0.05;
  MeasurementSystem sys{40, 0, n, R, H};
  MeasurementRecorder rec({sys}, 5);
  rec.start(0);
  Cloud cloud;
  const auto re = sys.r_edges(), ze = sys.z_edges();
  for (int layer = 0; layer < n; ++layer)
    for (int ann = 0; ann < n; ++ann) {
      // An uneven point inside each cell (not its centre).
      const double fr = uneven ? 0.3 + 0.1 * layer : 0.37, fz = uneven ? 0.6 - 0.1 * ann : 0.6;
      const double r = re[ann] + fr * (re[ann + 1] - re[ann]), z = ze[layer] + fz * (ze[layer + 1] - ze[layer]);
      if (r_at) r_at->push_back(r);
      if (z_at) z_at->push_back(z);
      for (double th : {-0.2, 0.0, 0.2}) {
        const double u = v_theta(r, z);
        cloud.add(cyl(r, th, z), {-u * std::sin(th), u * std::cos(th), 0.1});
      }
    }
  cloud.sample_into(rec, 0.001);
  const SystemResult res = analyse(rec, 0, 1.0, AttritionLaw{});
  return std::vector<double>(res.strain_rate_1_s.begin(), res.strain_rate_1_s.begin() + n * n);
}

TEST(MeasurementCells, StrainRateOfKnownFlows) {
  // Rigid rotation: zero (to round-off against omega), with the cells' mass
  // centres scattered.
  for (int n : {2, 3, 4})
    for (double g : gamma_dot_of(
             n, [](double r, double) { return 8.17 * r; }, nullptr, nullptr, true))
      EXPECT_LT(g, 1e-12 * 8.17);
  // v = b r^2 on a grid whose columns share a radius: with three or more
  // divisions the parabola is exact, gamma_dot = 1/2 |2 b r - b r| = b r / 2;
  // with two, the slope b (r0 + r1) replaces 2 b r.
  const double b = 50.0;
  for (int n : {3, 4}) {
    std::vector<double> r;
    const auto g = gamma_dot_of(
        n, [b](double rr, double) { return b * rr * rr; }, &r);
    for (int k = 0; k < n * n; ++k) EXPECT_NEAR(g[k], 0.5 * b * r[k], 1e-12 * b * 0.047);
  }
  {
    std::vector<double> r;
    const auto g = gamma_dot_of(
        2, [b](double rr, double) { return b * rr * rr; }, &r);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(g[k], 0.5 * std::abs(b * (r[(k / 2) * 2] + r[(k / 2) * 2 + 1]) - b * r[k]), 1e-12 * b * 0.047);
  }
  // v = a z on a grid whose rows share a height and columns a radius:
  // dv/dz = a and dv/dr - v/r = -a z / r exactly, so
  // gamma_dot = a/2 sqrt(1 + (z/r)^2): a/2 where z << r (the spec's v/r term
  // keeps it from being a/2 everywhere).
  for (int n : {2, 3, 4}) {
    const double R = 0.047, H = 0.05, a = 3.0;
    MeasurementSystem sys{40, 0, n, R, H};
    std::vector<double> r(n * n), z(n * n), v(n * n);
    std::vector<unsigned char> filled(n * n, 1);
    const auto re = sys.r_edges(), ze = sys.z_edges();
    for (int k = 0; k < n * n; ++k) {
      r[k] = 0.5 * (re[k % n] + re[k % n + 1]) + 0.004;
      z[k] = 0.5 * (ze[k / n] + ze[k / n + 1]);
      v[k] = a * z[k];
    }
    const StrainRate s = strain_rate(n, r, z, v, filled);
    for (int k = 0; k < n * n; ++k) {
      EXPECT_NEAR(s.shear_z[k], a, 1e-12 * a);
      EXPECT_NEAR(s.shear_r[k], -a * z[k] / r[k], 1e-12 * a);
      EXPECT_NEAR(s.gamma_dot[k], 0.5 * a * std::sqrt(1 + z[k] * z[k] / (r[k] * r[k])), 1e-12 * a);
    }
    // Cells left empty are skipped: the column's slope through the others
    // stays exact for this linear field.
    if (n == 2) continue;
    filled[n] = 0;
    const StrainRate t = strain_rate(n, r, z, v, filled);
    EXPECT_EQ(t.gamma_dot[n], 0);
    EXPECT_NEAR(t.shear_z[0], a, 1e-12 * a);
    EXPECT_NEAR(t.shear_z[2 * n], a, 1e-12 * a);
  }
}

TEST(Attrition, ConstantStressAndStrainGiveTheShearCellLaw) {
  const AttritionLaw law;
  const int cells = 9, intervals = 72;
  const double tau = 2.1e4, g = 0.013;
  std::vector<double> chi(cells * intervals, 1.0 / cells), t(cells * intervals, tau), s(cells * intervals, g);
  const double w1 = attrition_one_revolution(law, cells, intervals, chi, t, s);
  const double closed = law.K_N * std::pow(tau / law.tau_ref_Pa * std::pow(intervals * g, law.phi), law.beta);
  EXPECT_NEAR(w1, closed, 1e-12 * closed);
  EXPECT_NEAR(w1, shear_cell_attrition(law, tau, intervals * g), 1e-12 * closed);
  // I revolutions of the same cycle: W_I = W_1 I^(phi beta).
  for (int I : {2, 5, 17}) {
    std::vector<double> chiI(cells * intervals * I, 1.0 / cells), tI(chiI.size(), tau), sI(chiI.size(), g);
    const double wI = attrition_one_revolution(law, cells, intervals * I, chiI, tI, sI);
    EXPECT_NEAR(attrition_after(law, w1, I), wI, 1e-12 * wI);
  }
  // Another material's fit: the law follows its parameters.
  const AttritionLaw other{0.5e6, 1.3, 1.1, 0.6};
  EXPECT_NEAR(attrition_one_revolution(other, cells, intervals, chi, t, s), 1.3 * std::pow(tau / 0.5e6 * std::pow(intervals * g, 1.1), 0.6),
              1e-12);
}

TEST(MeasurementCells, EmptyCellsAreFlaggedAndNeverNaN) {
  MeasurementRecorder rec({{25, 0, 3, 0.047, 0.05}, {10, 0, 4, 0.047, 0.05}}, 5);
  rec.start(0);
  Cloud cloud;
  Mat3<double> s{};
  add_outer(s, Vec3<double>{0, 0, -1}, Vec3<double>{0, 0, -0.001});
  // Particles in the bottom-inner cell of the 3x3 grid only, in two intervals.
  cloud.add(cyl(0.01, 0.01, 0.005), {0, 0.1, 0}, s);
  cloud.add(cyl(0.012, -0.01, 0.004), {0, 0.2, 0}, s);
  cloud.sample_into(rec, 0.01);
  cloud.sample_into(rec, 0.2);
  for (int sys = 0; sys < 2; ++sys) {
    const SystemResult r = analyse(rec, sys, 8.17, AttritionLaw{});
    EXPECT_EQ(r.sampled_intervals, 2);
    EXPECT_TRUE(std::isfinite(r.W_one_revolution_percent));
    for (auto* v : {&r.tau_D_Pa, &r.sqrt_J2_Pa, &r.v_theta_m_s, &r.strain_rate_1_s, &r.strain, &r.mass_fraction, &r.particles,
                    &r.cell_tau_D_Pa, &r.cell_sqrt_J2_Pa, &r.cell_strain_per_rev, &r.cell_particles_mean})
      for (double x : *v) EXPECT_TRUE(std::isfinite(x));
    const int cells = r.system.divisions * r.system.divisions;
    for (int k = 0; k < r.intervals; ++k)
      for (int c = 0; c < cells; ++c) {
        const std::size_t e = std::size_t(k) * cells + c;
        if (r.empty[e]) {
          EXPECT_EQ(r.mass_fraction[e], 0);
          EXPECT_EQ(r.tau_D_Pa[e], 0);
          EXPECT_EQ(r.strain[e], 0);
        }
      }
    EXPECT_EQ(r.empty[0], 0);  // interval 0, cell 1 held both particles
    EXPECT_EQ(r.mass_fraction[0], 1.0);
    EXPECT_EQ(r.empty[cells - 1], 1);  // the top-outer cell never did
    EXPECT_EQ(r.empty_cell_intervals, 2 * (cells - 1));
  }
}

// The intervals are counted from theta_imp = 0 (blade 1's tip on the
// sectors' centre line, here 30 deg): two measurements of the same cycle
// that begin at different impeller angles (one before the origin, one
// half a revolution on) bin every instant alike and give the same W, bit
// for bit. (Counted from the start, as before, the second's tables are
// rotated by 25 intervals and its W differs.) W by origin: row o is the
// attrition sum begun at interval o, the same arithmetic as the arrays
// rotated by hand; the cumulative form makes it vary.
TEST(MeasurementCells, IntervalsCountFromTheImpellerAngleNotTheStart) {
  const double centre_deg = 30, step = 2 * M_PI / 144;  // two instants per 5 deg interval
  auto cloud_at = [&](int j) {                          // the bed at instant j of the cycle: stress and shear vary with the angle
    Cloud c;
    const double theta = (j + 0.5) * step, a = 1 + 0.8 * std::cos(theta) + 0.3 * std::sin(3 * theta);
    for (int i = 0; i < 6; ++i) {
      Mat3<double> s{};
      add_outer(s, Vec3<double>{0.2, 0.1 * i, -a}, Vec3<double>{0, 0, -0.001});
      c.add(cyl(0.006 + 0.007 * i, centre_deg * M_PI / 180, 0.004 + 0.007 * i), {0, a * 0.01 * i, 0}, s);
    }
    return c;
  };
  std::vector<double> w;
  std::vector<std::vector<double>> tables;
  for (int first : {-20, 50}) {  // before the origin (impeller angles below 30 deg), and 25 intervals on
    MeasurementConfig m;
    m.centre_deg = centre_deg;
    MeasurementRecorder rec(measurement_systems(m, 0.047, 0.05), m.interval_deg);
    const double origin = centre_deg * M_PI / 180;
    rec.start(origin + first * step);
    for (int j = first; j < first + 144; ++j) cloud_at((j + 144) % 144).sample_into(rec, origin + (j + 0.5) * step);
    const SystemResult r = analyse(rec, 4, 8.17, m.law);
    w.push_back(r.W_one_revolution_percent);
    tables.push_back(r.tau_D_Pa);
    tables.back().insert(tables.back().end(), r.strain.begin(), r.strain.end());
    EXPECT_EQ(r.sampled_intervals, 72);
    EXPECT_DOUBLE_EQ(r.theta_imp_deg[0], 2.5);
    ASSERT_EQ(r.W_by_origin_percent.size(), 72u);
    EXPECT_EQ(r.W_by_origin_percent[0], r.W_one_revolution_percent);
    // Origin 25 by hand: the interval tables rotated by 25 rows.
    const int cells = 9, o = 25;
    std::vector<double> chi(r.mass_fraction.size()), tau(chi.size()), g(chi.size());
    for (int k = 0; k < 72; ++k)
      for (int c = 0; c < cells; ++c) {
        const std::size_t from = std::size_t((k + o) % 72) * cells + c, to = std::size_t(k) * cells + c;
        chi[to] = r.mass_fraction[from], tau[to] = r.tau_D_Pa[from], g[to] = r.strain[from];
      }
    EXPECT_EQ(r.W_by_origin_percent[o], attrition_one_revolution(m.law, cells, 72, chi, tau, g));
    const auto [lo, hi] = std::minmax_element(r.W_by_origin_percent.begin(), r.W_by_origin_percent.end());
    EXPECT_GT(*hi - *lo, 0.01 * r.W_one_revolution_percent);
  }
  EXPECT_GT(w[0], 0);
  EXPECT_EQ(w[0], w[1]);
  EXPECT_TRUE(same_bits(tables[0], tables[1]));
}

// Everything the analysis reports is bitwise the same on 1, 2 and 4 threads.
TEST(MeasurementCells, ThreadCountLeavesResultsBitwiseUnchanged) {
  Cloud cloud;
  SplitMix64 rng(11);
  for (int i = 0; i < 20000; ++i) {
    Mat3<double> s{};
    add_outer(s, Vec3<double>{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5},
              Vec3<double>{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5} * 0.003);
    cloud.add(cyl(0.047 * std::sqrt(rng.uniform()), 2 * M_PI * rng.uniform(), 0.06 * rng.uniform()),
              {rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5}, s, 1e-5 * (1 + rng.uniform()));
  }
  std::vector<std::vector<double>> reports;
  for (int threads : {1, 2, 4}) {
    omp_set_num_threads(threads);
    MeasurementConfig m;
    MeasurementRecorder rec(measurement_systems(m, 0.047, 0.05), m.interval_deg);
    rec.start(0.3);
    for (int k = 0; k < 30; ++k) cloud.sample_into(rec, 0.3 + 0.05 * k);
    std::vector<double> all;
    for (int s = 0; s < 9; ++s) {
      const SystemResult r = analyse(rec, s, 8.17, m.law);
      all.push_back(r.W_one_revolution_percent);
      all.push_back(r.particles_per_cell_mean);
      for (auto* v : {&r.tau_D_Pa, &r.sqrt_J2_Pa, &r.v_theta_m_s, &r.strain, &r.mass_fraction}) all.insert(all.end(), v->begin(), v->end());
    }
    reports.push_back(all);
  }
  EXPECT_GT(reports[0][0], 0);
  EXPECT_TRUE(same_bits(reports[0], reports[1]));
  EXPECT_TRUE(same_bits(reports[0], reports[2]));
}

}  // namespace
}  // namespace mixstress::testing
