#pragma once
// Brute-force references for the capsule geometry tests: distances by dense
// sampling of an axis with the exact distance to the other segment or piece.
#include <algorithm>
#include <cmath>

#include "host/random.hpp"
#include "kernels/capsule_walls.hpp"

namespace mixstress::capsule_testing {

using V = Vec3<double>;

V random_unit(SplitMix64& rng) {
  for (;;) {
    const V v{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double n2 = norm2(v);
    if (n2 > 0.01 && n2 <= 1) return (1 / std::sqrt(n2)) * v;
  }
}

// Distance from p to the segment c + t e, |t| <= a (exact: a clamped
// projection).
double point_segment(V p, V c, V e, double a) {
  const double t = std::clamp(dot(p - c, e), -a, a);
  return norm(p - (c + t * e));
}

// Minimum over s in [lo, hi] of g by dense sampling, then a ternary search
// in the bracket of the best sample (exact where g is unimodal there).
template <class G>
double sampled_minimum(const G& g, double lo, double hi, int n, double* s_min = nullptr) {
  int kb = 0;
  double best = g(lo);
  for (int k = 1; k <= n; ++k) {
    const double v = g(lo + (hi - lo) * k / n);
    if (v < best) best = v, kb = k;
  }
  double l = lo + (hi - lo) * std::max(kb - 1, 0) / n, h = lo + (hi - lo) * std::min(kb + 1, n) / n;
  for (int it = 0; it < 200; ++it) {
    const double m1 = l + (h - l) / 3, m2 = h - (h - l) / 3;
    if (g(m1) <= g(m2)) h = m2;
    else l = m1;
  }
  double s = kb * (hi - lo) / n + lo;
  if (g(0.5 * (l + h)) < best) best = g(0.5 * (l + h)), s = 0.5 * (l + h);
  if (s_min) *s_min = s;
  return best;
}

struct Rod {
  V c, e;
  double a, r;
};

double segment_distance(const Rod& i, const Rod& j) {
  return sampled_minimum([&](double s) { return point_segment(i.c + s * i.e, j.c, j.e, j.a); }, -i.a, i.a, 4000);
}

const ParallelTolerance<double> kNever{0, 0};  // the single-point regime only
const ParallelTolerance<double> kTol{1e-12, 4e-12};

}  // namespace mixstress::capsule_testing
