#pragma once
// Strain rate of the cell-averaged tangential velocity (spec section 4):
//   gamma_dot = 1/2 sqrt((d v_theta/dr - v_theta/r)^2 + (d v_theta/dz)^2).
// Each cell's mean velocity is placed at its mass centre (mass-weighted mean
// radius r and height z of its particles in that interval). The radial term
// differences v_theta along a row; the vertical term differences
// Omega = v_theta / r along a column (r dOmega/dz equals dv/dz in the
// continuum but ignores that the cells of a column sit at slightly different
// radii). So a rigid rotation gives exactly zero whatever the arrangement of
// the particles, and v = a z, v = b r^2 (three or more divisions) give their
// closed forms. Derivatives use only cells that held particles ("filled"):
// through three filled cells (the cell and its nearest filled neighbours on
// each side; at an end of the line the next two inward) the derivative is
// that of the parabola through them, exact for quadratics on any spacing;
// with two filled cells it is their slope; with one it is zero. An empty cell
// gets gamma_dot = 0. The two-point stencil (an estimator to compare with,
// `--strain-stencil two-point`) takes instead the chord between the nearest
// filled neighbours on each side (at an end, the cell and the next one
// inward): exact for linear fields, and for quadratics on an even spacing.
// docs/measurement.md states the rules with their tests.
#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace mixstress {

// d/dx at x0 of the parabola through (x[k], f[k]), k = 0..2 (distinct x).
inline double parabola_slope(const double x[3], const double f[3], double x0) {
  double d = 0;
  for (int k = 0; k < 3; ++k) {
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    d += f[k] * ((x0 - x[a]) + (x0 - x[b])) / ((x[k] - x[a]) * (x[k] - x[b]));
  }
  return d;
}

enum class StrainStencil { parabola, two_point };

// Derivative at every filled point of a line of n points, entries `stride`
// apart in x, f, filled and out; empty points get 0.
inline void line_slopes(int n, const double* x, const double* f, const unsigned char* filled, int stride, double* out,
                        StrainStencil stencil = StrainStencil::parabola) {
  int idx[64], m = 0;
  for (int k = 0; k < n; ++k) {
    out[k * stride] = 0;
    if (filled[k * stride]) idx[m++] = k;
  }
  for (int p = 0; p < m && m >= 2; ++p) {
    const int k = idx[p];
    if (m == 2) {
      const int a = idx[0] * stride, b = idx[1] * stride;
      out[k * stride] = (f[b] - f[a]) / (x[b] - x[a]);
      continue;
    }
    if (stencil == StrainStencil::two_point) {
      const int a = idx[std::max(p - 1, 0)] * stride, b = idx[std::min(p + 1, m - 1)] * stride;
      out[k * stride] = (f[b] - f[a]) / (x[b] - x[a]);
      continue;
    }
    const int first = std::min(std::max(p - 1, 0), m - 3);
    double xs[3], fs[3];
    for (int q = 0; q < 3; ++q) {
      xs[q] = x[idx[first + q] * stride];
      fs[q] = f[idx[first + q] * stride];
    }
    out[k * stride] = parabola_slope(xs, fs, x[k * stride]);
  }
}

struct StrainRate {
  std::vector<double> shear_r, shear_z;  // 1/s: dv/dr - v/r and r dOmega/dz
  std::vector<double> gamma_dot;         // 1/s
};

// Cells k = layer * n + annulus (n <= 64); r, z = mass centre, v_theta and
// filled per cell.
inline StrainRate strain_rate(int n, std::span<const double> r, std::span<const double> z, std::span<const double> v_theta,
                              std::span<const unsigned char> filled, StrainStencil stencil = StrainStencil::parabola) {
  const int cells = n * n;
  std::vector<double> omega(cells, 0.0), d_dr(cells), d_dz(cells);
  for (int k = 0; k < cells; ++k)
    if (filled[k] && r[k] > 0) omega[k] = v_theta[k] / r[k];
  for (int layer = 0; layer < n; ++layer) {
    const int o = layer * n;
    line_slopes(n, r.data() + o, v_theta.data() + o, filled.data() + o, 1, d_dr.data() + o, stencil);
  }
  for (int annulus = 0; annulus < n; ++annulus)
    line_slopes(n, z.data() + annulus, omega.data() + annulus, filled.data() + annulus, n, d_dz.data() + annulus, stencil);
  StrainRate out{std::vector<double>(cells, 0.0), std::vector<double>(cells, 0.0), std::vector<double>(cells, 0.0)};
  for (int k = 0; k < cells; ++k) {
    if (!filled[k]) continue;
    out.shear_r[k] = d_dr[k] - omega[k];
    out.shear_z[k] = r[k] * d_dz[k];
    out.gamma_dot[k] = 0.5 * std::sqrt(out.shear_r[k] * out.shear_r[k] + out.shear_z[k] * out.shear_z[k]);
  }
  return out;
}

}  // namespace mixstress
