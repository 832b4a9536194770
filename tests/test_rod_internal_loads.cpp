// Internal loads and surface stresses of a rod (kernels/rod_internal_loads.hpp)
// against the analytic cases of ../shared/spec/rod-stresses.md: a beam on two
// supports under a central load, free fall, spinning about a perpendicular
// axis, pure torsion, pure compression; the cut from both sides under random
// loads; the stresses' resultants over the section; the principal-stress
// formula against an eigen-decomposition of the full 3 x 3 tensor.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "../kernels/capsule_geometry.hpp"
#include "../kernels/rod_internal_loads.hpp"
#include "host/random.hpp"

namespace mixstress {
namespace {

constexpr double kR = 1.5e-3, kA = 3e-3, kDensity = 1500;  // an AR 3 rod of 3 mm, kg/m^3
const Vec3<double> kX{1, 0, 0}, kY{0, 1, 0}, kZ{0, 0, 1}, kZero{0, 0, 0};

RodBody<double> rod(Vec3<double> axis, Vec3<double> omega = kZero, Vec3<double> g = kZero, double a = kA) {
  return {axis, a, kR, capsule_inertia(kDensity, kR, a).mass, omega, g};
}

SectionResultants<double> cut(const RodBody<double>& b, const std::vector<RodPointLoad<double>>& loads, double s) {
  const RodInertialState<double> st = rod_inertial_state(b, loads.data(), std::int64_t(loads.size()));
  return section_resultants(rod_part_loads(b, st, loads.data(), std::int64_t(loads.size()), s, true), b.axis);
}

double norm(Vec3<double> v) { return std::sqrt(norm2(v)); }

Vec3<double> direction(SplitMix64& rng) {
  const double z = rng.uniform(-1, 1), phi = rng.uniform(0, 2 * M_PI), s = std::sqrt(1 - z * z);
  return {s * std::cos(phi), s * std::sin(phi), z};
}

// The line moments of the whole rod are capsule_inertia's mass and moments
// (1e-13), for a rod and a sphere.
TEST(RodInternalLoads, LineMomentsGiveTheCapsuleInertia) {
  for (double a : {kA, 0.0, 7e-3}) {
    const CapsuleInertia<double> in = capsule_inertia(kDensity, kR, a);
    const RodInertialState<double> st = rod_inertial_state<double>(rod(kX, kZero, kZero, a), nullptr, 0);
    const LineMoments<double> m = capsule_line_moments(-(a + kR), a + kR, a, kR);
    EXPECT_NEAR(st.line_density_kg_m * m.m0, in.mass, 1e-13 * in.mass);
    EXPECT_NEAR(st.line_density_kg_m, kDensity * M_PI * kR * kR, 1e-12 * st.line_density_kg_m);
    EXPECT_NEAR(st.inertia_perp, in.perp, 1e-13 * in.perp);
    EXPECT_NEAR(st.inertia_axial, in.axial, 1e-13 * in.axial);
    EXPECT_NEAR(m.m1, 0, 1e-25);
  }
  // A part is the sum of its pieces.
  const LineMoments<double> lo = capsule_line_moments(-4e-3, 1e-3, kA, kR), hi = capsule_line_moments(1e-3, 4.2e-3, kA, kR);
  const LineMoments<double> all = capsule_line_moments(-4e-3, 4.2e-3, kA, kR);
  EXPECT_NEAR(lo.m0 + hi.m0, all.m0, 1e-18);
  EXPECT_NEAR(lo.m1 + hi.m1, all.m1, 1e-20);
  EXPECT_NEAR(lo.m2 + hi.m2, all.m2, 1e-22);
  EXPECT_NEAR(lo.k0 + hi.k0, all.k0, 1e-24);
}

// Supports F/2 under the rod at s = +-l, F down on top at the centre:
// |M_b| = F (l - |s|) / 2 between the supports (F L_span / 4 at the centre),
// 0 beyond; |V| = F/2 between, 0 beyond; N = T = 0. The top fibre at the
// centre in compression, sigma = -M r / I, and the profile's peak there.
TEST(RodInternalLoads, SimplySupportedCentralLoad) {
  const double F = 2.0, l = 2e-3;
  const std::vector<RodPointLoad<double>> loads{
      {{0, 0, F / 2}, {-l, 0, -kR}, kZero}, {{0, 0, F / 2}, {l, 0, -kR}, kZero}, {{0, 0, -F}, {0, 0, kR}, kZero}};
  const RodBody<double> b = rod(kX);
  for (double s : {-2.9e-3, -2.5e-3, -1.5e-3, -0.5e-3, 0.0, 0.5e-3, 1e-3, 1.99e-3, 2.5e-3, 3e-3}) {
    const SectionResultants<double> q = cut(b, loads, s);
    const bool inside = std::abs(s) < l;
    EXPECT_NEAR(norm(q.bending_Nm), inside ? F * (l - std::abs(s)) / 2 : 0, 1e-15) << s;
    EXPECT_NEAR(norm(q.shear_N), inside ? F / 2 : 0, 1e-14) << s;
    EXPECT_NEAR(q.axial_N, 0, 1e-15);
    EXPECT_NEAR(q.twist_Nm, 0, 1e-18);
  }
  const SectionResultants<double> mid = cut(b, loads, 0);
  const double I = M_PI * std::pow(kR, 4) / 4, M = F * 2 * l / 4;
  EXPECT_NEAR(surface_stress(mid, kX, section_reference(kX), kR).sigma_Pa, -M * kR / I, 1e-9 * M * kR / I);
  EXPECT_NEAR(surface_stress(mid, kX, -section_reference(kX), kR).sigma_Pa, M * kR / I, 1e-9 * M * kR / I);
  // At the neutral axis, Jourawski's 4 |V| / (3A).
  EXPECT_NEAR(std::abs(surface_stress(cut(b, loads, 1e-3), kX, kY, kR).tau_Pa), 4 * (F / 2) / (3 * M_PI * kR * kR), 1e-6);
  std::vector<double> axial(21), shear(21), twist(21), bending(21), stress(21 * 16), cos_sin;
  rod_profile_angles(16, cos_sin);
  const RodProfilePeak<double> peak =
      rod_stress_profile(b, loads.data(), 3, 21, 16, cos_sin.data(),
                         RodProfileOut<double>{axial.data(), shear.data(), twist.data(), bending.data(), stress.data()});
  // The profile's stresses are surface_stress's at each angle.
  const Vec3<double> u = section_reference(kX), v = cross(kX, u);
  for (int j : {3, 10, 17})
    for (int k = 0; k < 16; ++k) {
      const double phi = 2 * M_PI * k / 16, s = rod_section_position(kA, j, 21);
      EXPECT_NEAR(stress[std::size_t(j * 16 + k)],
                  max_abs_principal(surface_stress(cut(b, loads, s), kX, std::cos(phi) * u + std::sin(phi) * v, kR)), 1e-9 * M * kR / I);
    }
  EXPECT_EQ(peak.section, 10);
  EXPECT_TRUE(peak.phi == 0 || peak.phi == 8) << peak.phi;
  EXPECT_NEAR(peak.stress_Pa, M * kR / I, 1e-9 * M * kR / I);
  EXPECT_NEAR(bending[10], M, 1e-15);
  EXPECT_NEAR(bending[0], 0, 1e-15);
}

// No contacts: under gravity, in any orientation and spinning about its
// own axis, every internal load is zero (to rounding of the loads' scale
// m g L).
// The same in any uniform field of acceleration (a body force per unit
// mass in any direction, 50 m/s^2 across the rod or along it).
TEST(RodInternalLoads, FreeFallCarriesNoLoad) {
  const Vec3<double> e = (1 / std::sqrt(14.0)) * Vec3<double>{1, 2, 3};
  for (const Vec3<double> g : {Vec3<double>{0, 0, -9.81}, 50.0 * e, Vec3<double>{50, -20, 5}}) {
    const RodBody<double> b = rod(e, 40.0 * e, g);
    const double load = b.mass_kg * std::sqrt(norm2(g)), scale = load * 2 * (kA + kR);
    for (double s : {-kA, -1e-3, 0.0, 2e-3, kA}) {
      const SectionResultants<double> q = cut(b, {}, s);
      EXPECT_NEAR(q.axial_N, 0, 1e-14 * load);
      EXPECT_NEAR(norm(q.shear_N), 0, 1e-14 * load);
      EXPECT_NEAR(norm(q.bending_Nm), 0, 1e-14 * scale);
      EXPECT_NEAR(q.twist_Nm, 0, 1e-14 * scale);
    }
  }
}

// Spinning at omega about z through the centre, axis along x: tension
// lambda omega^2 ((a^2 - s^2) / 2 + (2/3) a r + r^2 / 4) (the cylinder's
// share and the cap's), no shear, bending or twist.
TEST(RodInternalLoads, SpinningRodTension) {
  const double w = 300;
  const RodBody<double> b = rod(kX, w * kZ);
  const double lambda = kDensity * M_PI * kR * kR;
  for (double s : {-kA, -2e-3, 0.0, 1e-3, kA}) {
    const SectionResultants<double> q = cut(b, {}, s);
    const double expected = lambda * w * w * ((kA * kA - s * s) / 2 + 2.0 / 3.0 * kA * kR + kR * kR / 4);
    EXPECT_NEAR(q.axial_N, expected, 1e-12 * expected) << s;
    EXPECT_NEAR(norm(q.shear_N), 0, 1e-12 * expected);
    EXPECT_NEAR(norm(q.bending_Nm), 0, 1e-12 * expected * kA);
  }
}

// A couple -2 r F about the axis at s = l (two tangential forces on opposite
// sides) and the opposite one at -l: T = -2 r F between, tau = T r / J,
// the largest principal stress |tau|; nothing else. And compression between
// forces on the end caps: N = -F, |sigma| = F / A.
TEST(RodInternalLoads, PureTorsionAndCompression) {
  const double F = 3.0, l = 2.5e-3;
  const std::vector<RodPointLoad<double>> twist{
      {{0, F, 0}, {l, 0, kR}, kZero}, {{0, -F, 0}, {l, 0, -kR}, kZero}, {{0, -F, 0}, {-l, 0, kR}, kZero}, {{0, F, 0}, {-l, 0, -kR}, kZero}};
  const RodBody<double> b = rod(kX);
  const double J = M_PI * std::pow(kR, 4) / 2;
  for (double s : {-2e-3, 0.0, 1e-3}) {
    const SectionResultants<double> q = cut(b, twist, s);
    EXPECT_NEAR(q.twist_Nm, -2 * kR * F, 1e-15);
    EXPECT_NEAR(norm(q.shear_N) + norm(q.bending_Nm) + std::abs(q.axial_N), 0, 1e-14);
    for (double phi : {0.0, 1.0, 2.5})
      EXPECT_NEAR(max_abs_principal(surface_stress(q, kX, std::cos(phi) * kZ - std::sin(phi) * kY, kR)), 2 * kR * F * kR / J, 1e-6);
  }
  EXPECT_NEAR(cut(b, twist, 2.8e-3).twist_Nm, 0, 1e-18);
  const std::vector<RodPointLoad<double>> squeeze{{{-F, 0, 0}, {kA + kR, 0, 0}, kZero}, {{F, 0, 0}, {-(kA + kR), 0, 0}, kZero}};
  for (double s : {-kA, 0.0, kA}) {
    const SectionResultants<double> q = cut(b, squeeze, s);
    EXPECT_NEAR(q.axial_N, -F, 1e-14);
    EXPECT_NEAR(max_abs_principal(surface_stress(q, kX, kZ, kR)), F / (M_PI * kR * kR), 1e-8);
  }
}

// Random contact loads on a turning rod under gravity: the part below the
// cut carries the opposite of the part above (the d'Alembert loads close
// the balance), to 1e-12 of the loads' scale.
TEST(RodInternalLoads, BothSidesOfTheCutAgree) {
  SplitMix64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3<double> e = direction(rng);
    const RodBody<double> b = rod(e, 200.0 * direction(rng), {0, 0, -9.81});
    std::vector<RodPointLoad<double>> loads;
    for (int k = 0; k < 5; ++k) {
      const double s = (2 * rng.uniform() - 1) * (kA + kR);
      loads.push_back({rng.uniform() * direction(rng), s * e + kR * direction(rng), 1e-4 * direction(rng)});
    }
    const RodInertialState<double> st = rod_inertial_state(b, loads.data(), 5);
    for (double s : {-kA, -1.3e-3, 0.0, 0.7e-3, kA}) {
      const SectionLoads<double> up = rod_part_loads(b, st, loads.data(), 5, s, true);
      const SectionLoads<double> down = rod_part_loads(b, st, loads.data(), 5, s, false);
      EXPECT_LT(norm(up.force_N + down.force_N), 1e-12);
      EXPECT_LT(norm(up.moment_Nm + down.moment_Nm), 1e-12 * (kA + kR));
    }
  }
}

// The surface stresses are a stress field whose resultants over the section
// are N and M_b: sigma = N/A + (e x M_b).rho / I integrated over the disc
// (midpoint rule, exact for a linear field up to the grid's area error).
TEST(RodInternalLoads, SectionStressesResolveToTheLoads) {
  SectionResultants<double> q{1.7, kZero, 0.0, {0, 2e-3, -1e-3}};
  const int nr = 400, nphi = 720;
  double n_sum = 0;
  Vec3<double> m_sum = kZero, area_sum{0, 0, 0};
  for (int i = 0; i < nr; ++i)
    for (int k = 0; k < nphi; ++k) {
      const double rho = (i + 0.5) * kR / nr, phi = (k + 0.5) * 2 * M_PI / nphi;
      const Vec3<double> n = std::cos(phi) * kY + std::sin(phi) * kZ;
      const double dA = rho * (kR / nr) * (2 * M_PI / nphi);
      // sigma at radius rho: surface_stress at the surface scaled to rho for the bending part.
      const SurfaceStress<double> at_r = surface_stress(q, kX, n, kR);
      const double sigma = q.axial_N / (M_PI * kR * kR) + (at_r.sigma_Pa - q.axial_N / (M_PI * kR * kR)) * rho / kR;
      n_sum += sigma * dA;
      m_sum += (sigma * dA) * cross(rho * n, kX);
      area_sum.x += dA;
    }
  EXPECT_NEAR(n_sum, q.axial_N, 1e-5 * q.axial_N);
  EXPECT_NEAR(m_sum.y, q.bending_Nm.y, 1e-5 * norm(q.bending_Nm));
  EXPECT_NEAR(m_sum.z, q.bending_Nm.z, 1e-5 * norm(q.bending_Nm));
}

// max_abs_principal against the eigenvalues of the full tensor sigma e e^T
// + tau (e t^T + t e^T) at random surface points.
TEST(RodInternalLoads, PrincipalStressMatchesEigenvalues) {
  SplitMix64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3<double> e = direction(rng), u = section_reference(e), t = cross(e, u);
    const SurfaceStress<double> s{1e7 * (2 * rng.uniform() - 1), 1e7 * (2 * rng.uniform() - 1)};
    Eigen::Matrix3d m;
    const double ev[3] = {e.x, e.y, e.z}, tv[3] = {t.x, t.y, t.z};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m(i, j) = s.sigma_Pa * ev[i] * ev[j] + s.tau_Pa * (ev[i] * tv[j] + tv[i] * ev[j]);
    const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues();
    EXPECT_NEAR(max_abs_principal(s), lambda.cwiseAbs().maxCoeff(), 1e-12 * 1e7);
  }
}

}  // namespace
}  // namespace mixstress
