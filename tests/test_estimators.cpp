// The estimators the method leaves open (docs/measurement.md, estimators):
// each stress estimator against a hand-computed particle with known contact
// forces, the strain-rate variants against closed forms, both readings of
// the attrition sum against their closed forms and their interval
// dependence, and the coarser intervals against a run recorded at them.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "host/bed_config_file.hpp"
#include "host/measurement_estimators.hpp"

namespace mixstress {
namespace {

constexpr double kDeg = M_PI / 180;

// e_r, e_theta, e_z at the lab angle `centre` as lab vectors.
struct Basis {
  Vec3<double> r, t, z;
  explicit Basis(double centre) : r{std::cos(centre), std::sin(centre), 0}, t{-std::sin(centre), std::cos(centre), 0}, z{0, 0, 1} {}
  Vec3<double> of(double a, double b, double c) const { return a * r + b * t + c * z; }
};

double tau_of(double rr, double tt, double zz) {
  return std::sqrt(((rr - tt) * (rr - tt) + (rr - zz) * (rr - zz) + (tt - zz) * (tt - zz)) / 6);
}

// One particle at radius 20 mm on a sector's centre line (30 deg), with three
// contacts of known forces (branch length a):
//  1: normal along e_r, force -F1 n plus a tangential T1 e_z;
//  2: normal 40 deg from e_z towards e_r (between the r and z faces; it is
//     the z face's, cos 40 > sin 40), force -F2 n plus a tangential T2 in
//     the r-z plane;
//  3: normal -(cos 20 e_theta + sin 20 e_z) (the theta face's), force -F3 n.
TEST(StressEstimators, HandComputedParticleInEachEstimator) {
  const double centre = 30 * kDeg, a = 1.2e-3, F1 = 3, F2 = 2, F3 = 1, T1 = 0.7, T2 = 0.5;
  const double c = std::cos(40 * kDeg), s = std::sin(40 * kDeg), c3 = std::cos(20 * kDeg), s3 = std::sin(20 * kDeg);
  const Basis e(centre);
  const Vec3<double> n1 = e.r, n2 = e.of(s, 0, c), n3 = e.of(0, -c3, -s3);
  const Vec3<double> f[3] = {-F1 * n1 + T1 * e.z, -F2 * n2 + T2 * e.of(c, 0, -s), -F3 * n3};
  const Vec3<double> l[3] = {a * n1, a * n2, a * n3};
  Mat3<double> full{};
  StressAlternatives<double> alt;
  for (int k = 0; k < 3; ++k) {
    add_outer(full, f[k], l[k]);
    add_contact_alternatives(alt, f[k], l[k], FaceBasis<double>{std::cos(centre), std::sin(centre)});
  }
  // The per-face sums: each contact's normal force on its face only.
  EXPECT_NEAR(alt.face[0], -F1 * a, 1e-15);
  EXPECT_NEAR(alt.face[1], -F3 * a * c3 * c3, 1e-15);
  EXPECT_NEAR(alt.face[2], -F2 * a * c * c, 1e-15);
  // Through a measurement system: the particle alone in the one cell.
  MeasurementSystem sys{25, 30, 1, 0.047, 0.05};
  MeasurementRecorder rec({sys}, 360);
  const Vec3<double> x = 0.02 * e.r + Vec3<double>{0, 0, 0.01}, v{0, 0, 0};
  const double inv_mass = 1;
  rec.sample(0.0, CellInputs<double>{1, &x, &v, &inv_mass, &full, &alt});
  const double V = sys.cell_volume_m3();
  // Diagonals in (r, theta, z), by hand.
  const double full_rr = -F1 * a - F2 * a * s * s + T2 * a * c * s, full_tt = -F3 * a * c3 * c3;
  const double full_zz = -F2 * a * c * c - T2 * a * s * c - F3 * a * s3 * s3;
  const double normal_rr = -F1 * a - F2 * a * s * s, normal_zz = -F2 * a * c * c - F3 * a * s3 * s3;
  const struct {
    StressEstimator estimator;
    double tau;
  } cases[] = {{StressEstimator::full, tau_of(full_rr, full_tt, full_zz) / V},
               {StressEstimator::normal_only, tau_of(normal_rr, full_tt, normal_zz) / V},
               {StressEstimator::per_face, tau_of(-F1 * a, -F3 * a * c3 * c3, -F2 * a * c * c) / V}};
  for (const auto& k : cases) {
    EstimatorChoice choice;
    choice.stress = k.estimator;
    const SystemResult r = analyse(rec, 0, 1.0, AttritionLaw{}, choice);
    EXPECT_NEAR(r.tau_D_Pa[0], k.tau, 1e-12 * k.tau) << int(k.estimator);
  }
  // The three differ here (the test can tell them apart).
  EXPECT_GT(std::abs(cases[0].tau - cases[1].tau), 1e-3 * cases[0].tau);
  EXPECT_GT(std::abs(cases[1].tau - cases[2].tau), 1e-3 * cases[1].tau);
}

TEST(StressEstimators, AxisAlignedNormalContactsGiveTheFullSumInEveryEstimator) {
  // Normals along the basis axes, forces normal: all three estimators agree.
  const double centre = -50 * kDeg;
  const Basis e(centre);
  Mat3<double> full{};
  StressAlternatives<double> alt;
  const Vec3<double> normals[] = {e.r, -1.0 * e.r, e.t, e.z, -1.0 * e.z};
  const double force[] = {2.0, 2.5, 0.4, 5.0, 4.0}, a = 2e-3;
  for (int k = 0; k < 5; ++k) {
    add_outer(full, -force[k] * normals[k], a * normals[k]);
    add_contact_alternatives(alt, -force[k] * normals[k], a * normals[k], FaceBasis<double>{std::cos(centre), std::sin(centre)});
  }
  for (int q = 0; q < 9; ++q) EXPECT_NEAR(alt.normal.m[q], full.m[q], 1e-15);
  const Mat3<double> cyl = to_cylindrical(full, std::cos(centre), std::sin(centre));
  for (int q = 0; q < 3; ++q) EXPECT_NEAR(alt.face[q], cyl.m[4 * q], 1e-15);
  EXPECT_NEAR(alt.face[0], -4.5 * a, 1e-15);  // both r faces summed
}

// A line of n cells: x evenly or unevenly spaced.
std::vector<double> slopes(const std::vector<double>& x, const std::vector<double>& f, StrainStencil stencil) {
  std::vector<unsigned char> filled(x.size(), 1);
  std::vector<double> out(x.size());
  line_slopes(int(x.size()), x.data(), f.data(), filled.data(), 1, out.data(), stencil);
  return out;
}

TEST(StrainEstimators, TwoPointStencilIsExactForLinesAndEvenQuadratics) {
  const std::vector<double> uneven{0.010, 0.013, 0.021, 0.026}, even{0.010, 0.015, 0.020, 0.025};
  std::vector<double> linear, quadratic;
  for (double x : uneven) linear.push_back(3 - 40 * x);
  for (double x : even) quadratic.push_back(50 * x * x);
  for (double d : slopes(uneven, linear, StrainStencil::two_point)) EXPECT_NEAR(d, -40, 1e-11);
  const auto q = slopes(even, quadratic, StrainStencil::two_point);
  // Inside: the central difference, 100 x; at an end, the chord to the next cell.
  EXPECT_NEAR(q[1], 100 * even[1], 1e-11);
  EXPECT_NEAR(q[2], 100 * even[2], 1e-11);
  EXPECT_NEAR(q[0], 50 * (even[0] + even[1]), 1e-11);
  EXPECT_NEAR(q[3], 50 * (even[2] + even[3]), 1e-11);
  // The parabola is exact for the quadratic on the uneven spacing, the
  // two-point stencil is not: they are different estimators.
  std::vector<double> quad_uneven;
  for (double x : uneven) quad_uneven.push_back(50 * x * x);
  const auto p = slopes(uneven, quad_uneven, StrainStencil::parabola), t = slopes(uneven, quad_uneven, StrainStencil::two_point);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(p[k], 100 * uneven[k], 1e-11);
  EXPECT_GT(std::abs(t[1] - 100 * uneven[1]), 1e-3);
}

// One particle per cell of a 3 x 3 grid, at (r_k, z_k), in rigid rotation.
MeasurementRecorder rigid_rotation(const MeasurementSystem& sys, const std::vector<double>& r, const std::vector<double>& z) {
  MeasurementRecorder rec({sys}, 360);
  std::vector<Vec3<double>> x, v;
  std::vector<double> inv_mass;
  std::vector<Mat3<double>> stress;
  const double omega = 8.17, c = std::cos(sys.centre_deg * kDeg), s = std::sin(sys.centre_deg * kDeg);
  for (std::size_t k = 0; k < r.size(); ++k) {
    x.push_back({r[k] * c, r[k] * s, z[k]});
    v.push_back({-omega * r[k] * s, omega * r[k] * c, 0});
    inv_mass.push_back(1);
    Mat3<double> m{};
    m.m[0] = -1e-3;  // a stress, so the cells have tau_D > 0
    stress.push_back(m);
  }
  rec.sample(0.0, CellInputs<double>{std::int64_t(x.size()), x.data(), v.data(), inv_mass.data(), stress.data(), nullptr});
  return rec;
}

TEST(StrainEstimators, CellCentrePlacementMatchesMassCentresWhereTheyCoincide) {
  const MeasurementSystem sys{25, 0, 3, 0.047, 0.05};
  const auto re = sys.r_edges(), ze = sys.z_edges();
  std::vector<double> r(9), z(9), r_off(9);
  for (int k = 0; k < 9; ++k) {
    const double r1 = re[k % 3], r2 = re[k % 3 + 1];
    r[k] = 2.0 / 3.0 * (r2 * r2 * r2 - r1 * r1 * r1) / (r2 * r2 - r1 * r1);  // the annulus's volume-weighted mean radius
    z[k] = 0.5 * (ze[k / 3] + ze[k / 3 + 1]);
    r_off[k] = r[k] + 0.003 * ((k * 7) % 3 - 1);  // the mass centres off the cell centres
  }
  for (StrainStencil stencil : {StrainStencil::parabola, StrainStencil::two_point}) {
    EstimatorChoice mass, centre;
    mass.stencil = centre.stencil = stencil;
    centre.velocity = StrainVelocity::cell_centre;
    // Particles at the cell centres: rigid rotation is strain-free either way.
    const MeasurementRecorder at = rigid_rotation(sys, r, z);
    for (const EstimatorChoice& ch : {mass, centre})
      for (double g : analyse(at, 0, 1.0, AttritionLaw{}, ch).strain_rate_1_s) EXPECT_LT(g, 1e-12 * 8.17);
    // Off the centres: the mass centre still gives zero, the cell centre not.
    const MeasurementRecorder off = rigid_rotation(sys, r_off, z);
    for (double g : analyse(off, 0, 1.0, AttritionLaw{}, mass).strain_rate_1_s) EXPECT_LT(g, 1e-12 * 8.17);
    double largest = 0;
    for (double g : analyse(off, 0, 1.0, AttritionLaw{}, centre).strain_rate_1_s) largest = std::max(largest, g);
    EXPECT_GT(largest, 0.01 * 8.17);
  }
}

TEST(AttritionSum, BothReadingsAgainstTheirClosedFormsAndTheIntervalCount) {
  const AttritionLaw law;
  const int cells = 4;
  const double tau = 2.1e4, per_rev = 0.9, pb = law.phi * law.beta;
  for (int intervals : {24, 72, 360}) {
    const double g = per_rev / intervals;
    std::vector<double> chi(cells * intervals, 1.0 / cells), t(cells * intervals, tau), s(cells * intervals, g);
    const double cumulative = attrition_one_revolution(law, cells, intervals, chi, t, s);
    const double powers = attrition_interval_powers(law, cells, intervals, chi, t, s);
    const double stress_term = law.K_N * std::pow(tau / law.tau_ref_Pa, law.beta);
    // Cumulative: the shear-cell law at the revolution's strain, whatever the interval count.
    EXPECT_NEAR(cumulative, stress_term * std::pow(per_rev, pb), 1e-12 * cumulative);
    // Per-interval powers: N g^(phi beta) = per_rev^(phi beta) N^(1 - phi beta).
    EXPECT_NEAR(powers, stress_term * intervals * std::pow(g, pb), 1e-12 * powers);
    EXPECT_NEAR(powers / cumulative, std::pow(intervals, 1 - pb), 1e-9 * powers / cumulative);
  }
}

TEST(AttritionSum, CoarserIntervalsAreTheRecordedOnesAdded) {
  // 1 deg intervals coarsened to 5 deg against a recorder that recorded 5 deg:
  // the same sums to round-off, so the same results.
  const MeasurementSystem sys{25, 10, 2, 0.047, 0.05};
  MeasurementRecorder fine({sys}, 1), coarse({sys}, 5);
  std::vector<Vec3<double>> x(3), v(3);
  std::vector<double> inv_mass(3, 1.0);
  std::vector<Mat3<double>> stress(3);
  for (int step = 0; step < 720; ++step) {
    const double angle = (10 + 0.5 * step + 0.25) * kDeg;
    for (int p = 0; p < 3; ++p) {
      const double rr = 0.01 + 0.012 * p + 1e-4 * std::sin(step + p), th = 10 * kDeg + 0.02 * std::cos(0.1 * step), zz = 0.01 + 0.015 * p;
      x[p] = {rr * std::cos(th), rr * std::sin(th), zz};
      v[p] = {-0.1 * (p + 1) * std::sin(th), 0.1 * (p + 1) * std::cos(th), 0};
      stress[p] = Mat3<double>{};
      stress[p].m[0] = -1e-3 * (1 + 0.3 * std::sin(0.05 * step + p));
      stress[p].m[8] = -2e-3;
    }
    const CellInputs<double> in{3, x.data(), v.data(), inv_mass.data(), stress.data(), nullptr};
    fine.sample(angle, in);
    coarse.sample(angle, in);
  }
  const MeasurementRecorder made = fine.coarsened(5);
  ASSERT_EQ(made.intervals(), 72);
  for (const EstimatorChoice& ch : {EstimatorChoice{}, EstimatorChoice{.sum = AttritionSum::interval_powers}}) {
    const SystemResult a = analyse(made, 0, 8.17, AttritionLaw{}, ch), b = analyse(coarse, 0, 8.17, AttritionLaw{}, ch);
    EXPECT_GT(b.W_one_revolution_percent, 0);
    EXPECT_NEAR(a.W_one_revolution_percent, b.W_one_revolution_percent, 1e-12 * b.W_one_revolution_percent);
    for (std::size_t e = 0; e < a.tau_D_Pa.size(); ++e) EXPECT_NEAR(a.tau_D_Pa[e], b.tau_D_Pa[e], 1e-12 * b.tau_D_Pa[e] + 1e-300);
  }
  // The rows beside the headline: one per other choice, and 5 and 15 deg for both sums.
  const auto rows = estimator_rows(fine, 8.17, AttritionLaw{}, EstimatorChoice{});
  ASSERT_EQ(rows.size(), 1u + 2 + 1 + 1 + 1 + 4);
  EXPECT_EQ(rows[0].name, "headline");
  EXPECT_EQ(rows[6].name, "interval 5 deg");
  EXPECT_DOUBLE_EQ(rows[6].interval_deg, 5);
  EXPECT_NEAR(rows[6].W_percent[0], analyse(coarse, 0, 8.17, AttritionLaw{}).W_one_revolution_percent, 1e-12 * rows[6].W_percent[0]);
  EXPECT_EQ(rows[9].name, "interval 15 deg, attrition_sum interval-powers");
}

TEST(EstimatorOptions, UnknownNamesAreRefusedNamingTheKeyAndTheChoices) {
  EstimatorChoice c;
  const EstimatorOption& stress = estimator_options()[0];
  stress.apply(c, "per-face", "--stress-estimator");
  EXPECT_EQ(c.stress, StressEstimator::per_face);
  try {
    stress.apply(c, "love", "--stress-estimator");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--stress-estimator: \"love\" must be \"full\", \"normal-only\" or \"per-face\"");
  }
  EXPECT_EQ(estimator_name(EstimatorChoice{}), "full, mass-centre, parabola, cumulative");
  const auto* o = estimator_option_of("measurement.attrition_sum");
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->choices(), "\"cumulative\" or \"interval-powers\"");
  EXPECT_EQ(estimator_option_of("measurement.interval_deg"), nullptr);
}

}  // namespace
}  // namespace mixstress
