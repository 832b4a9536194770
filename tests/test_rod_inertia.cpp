// The moments of inertia of a sphero-cylinder of a given mass and the
// smallest effective contact masses that limit a rod's time step
// (kernels/rigid_rotation.hpp, kernels/capsule_geometry.hpp), against a
// quadrature, the thin-rod and sphere limits and a scan of the general form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../kernels/capsule_geometry.hpp"
#include "../kernels/rigid_rotation.hpp"

namespace mixstress {
namespace {

// Principal moments of a sphero-cylinder of a given mass
// (capsule_inertia_for_mass) against a quadrature over thin disks (1e-9), and the sphere at half length 0.
TEST(RodInertia, SpherocylinderInertiaMatchesQuadrature) {
  const double m = 2.0, r = 0.3, a = 0.8;
  const CapsuleInertia<double> I = capsule_inertia_for_mass(m, r, a);
  const int slices = 200000;
  const double z_end = a + r, dz = 2 * z_end / slices;
  double vol = 0, axial = 0, perp = 0;  // per unit density / pi
  for (int k = 0; k < slices; ++k) {
    const double z = -z_end + (k + 0.5) * dz, c = std::fabs(z) - a;
    const double rho2 = c > 0 ? r * r - c * c : r * r;
    vol += rho2 * dz;
    axial += rho2 * dz * rho2 / 2;
    perp += rho2 * dz * (rho2 / 4 + z * z);
  }
  EXPECT_NEAR(I.axial, m * axial / vol, 1e-9 * I.axial);
  EXPECT_NEAR(I.perp, m * perp / vol, 1e-9 * I.perp);
  const CapsuleInertia<double> ball = capsule_inertia_for_mass(m, r, 0.0);
  EXPECT_NEAR(ball.axial, 0.4 * m * r * r, 1e-15);
  EXPECT_NEAR(ball.perp, 0.4 * m * r * r, 1e-15);
}

// The effective contact mass: a slender rod struck at its end m/4 (the
// thin rod's moment exactly; a sphero-cylinder of radius a/1e4 to 1e-3), a
// sphere's normal contact m, its tangential one 2m/7; the general form
// reduces to the lever-arm one for a force normal to the axis.
TEST(RodInertia, EffectiveContactMassLimits) {
  const double m = 1.5, a = 0.01;
  EXPECT_NEAR(effective_contact_mass(m, m * (2 * a) * (2 * a) / 12, a), m / 4, 1e-15);
  const double r = a * 1e-4;
  EXPECT_NEAR(rod_normal_contact_mass(m, capsule_inertia_for_mass(m, r, a).perp, a), m / 4, 1e-3 * m);
  const CapsuleInertia<double> ball = capsule_inertia_for_mass(m, r, 0.0);
  EXPECT_NEAR(rod_normal_contact_mass(m, ball.perp, 0.0), m, 1e-15);
  EXPECT_NEAR(effective_contact_mass(m, ball.perp, r), 2 * m / 7, 1e-15);
  EXPECT_NEAR(rod_tangential_contact_mass(m, ball.axial, ball.perp, 0.0, r), 2 * m / 7, 1e-15);
  const Vec3<double> n{0, 0.6, 0.8}, b{0.3, 0.6, 0.8}, j{1, 0, 0};  // w = b x j = (0, 0.8, -0.6) 2, normal to n
  EXPECT_NEAR(effective_contact_mass(m, 0.2, 0.7, n, 2.0 * b, j), effective_contact_mass(m, 0.7, norm(cross(2.0 * b, j))), 1e-14);
}

// The smallest effective masses of sphero-cylinders against a scan of the
// general form over surface points and force directions (normal: the
// outward normal; tangential: every direction in the tangent plane), from
// a sphere to a slender rod: the closed forms to 1e-5 (the scan's grid), and
// no scanned point below them. A thin cylinder twisted and tumbled at its
// rim: m/6.
TEST(RodInertia, SmallestContactMassesOfRodsMatchAScan) {
  const double m = 2.0, r = 1.0;
  const Vec3<double> e{0, 0, 1};
  for (double a : {0.0, 0.3, 1.0, 3.0, 20.0}) {
    const CapsuleInertia<double> I = capsule_inertia_for_mass(m, r, a);
    double normal = m, tangential = m;
    auto at = [&](Vec3<double> b, Vec3<double> nu) {  // surface point b, outward normal nu
      normal = std::min(normal, effective_contact_mass(m, I.axial, I.perp, e, b, nu));
      const Vec3<double> t1 = (1 / norm(cross(nu, {0.3, 1, 0}))) * cross(nu, {0.3, 1, 0}), t2 = cross(nu, t1);
      for (int k = 0; k < 360; ++k) {
        const double psi = M_PI * k / 360;
        tangential = std::min(tangential, effective_contact_mass(m, I.axial, I.perp, e, b, std::cos(psi) * t1 + std::sin(psi) * t2));
      }
    };
    for (int k = 0; k <= 400; ++k) {
      const double theta = 0.5 * M_PI * k / 400;  // on the cap, from the tip
      const Vec3<double> nu{std::sin(theta), 0, std::cos(theta)};
      at(a * e + r * nu, nu);
      at((a * k / 400) * e + r * Vec3<double>{1, 0, 0}, {1, 0, 0});  // on the cylinder
    }
    const double normal_closed = rod_normal_contact_mass(m, I.perp, a);
    const double tangential_closed = rod_tangential_contact_mass(m, I.axial, I.perp, a, r);
    std::printf("a/r = %4.1f: normal m_eff/m %.6f (scan %.6f), tangential %.6f (scan %.6f)\n", a, normal_closed / m, normal / m,
                tangential_closed / m, tangential / m);
    EXPECT_NEAR(normal, normal_closed, 1e-5 * m) << a;
    EXPECT_NEAR(tangential, tangential_closed, 1e-5 * m) << a;
    EXPECT_GT(normal, normal_closed * (1 - 1e-12)) << a;
    EXPECT_GT(tangential, tangential_closed * (1 - 1e-12)) << a;
  }
  // Thin cylinder (I_axial = m r^2/2, I_perp = m a^2/3, a >> r): rim m/6.
  EXPECT_NEAR(rod_tangential_contact_mass(m, m * r * r / 2, m * 1e6 / 3, 1e3, r), m / 6, 1e-5 * m);
}

}  // namespace
}  // namespace mixstress
