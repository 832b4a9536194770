#pragma once
// Axis ticks a reader takes in at a glance: steps of 1, 2 or 5 times a power
// of ten, about 5-10 per axis, labels with as many decimals as the step
// needs. VTK's own ticks follow the pixel size of the plot (30+ on a
// 1600 px axis) and print every digit of the range.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace mixstress::render {

struct Ticks {
  double step = 0;
  std::vector<double> positions;
  std::vector<std::string> labels;
};

// The 1-2-5 step giving at least 4 and at most `max_ticks` ticks in
// [lo, hi] (the smallest such step that keeps the count within the limit);
// integer_step: at least 1 (counts, such as threads). Empty if the range is
// empty or not finite.
inline Ticks nice_ticks(double lo, double hi, int max_ticks = 10, bool integer_step = false) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo) || max_ticks < 2) return t;
  const double span = hi - lo;
  double step = std::pow(10.0, std::floor(std::log10(span / max_ticks)));
  for (int i = 0; i < 8; ++i) {  // 1, 2, 5, 10, 20, ... x the power until the count fits
    const double base = step * std::pow(10.0, i / 3);
    const double candidate = base * (i % 3 == 0 ? 1 : i % 3 == 1 ? 2 : 5);
    if (integer_step && candidate < 1) continue;
    if (std::floor(hi / candidate) - std::ceil(lo / candidate) + 1 <= max_ticks) {
      step = candidate;
      break;
    }
  }
  if (integer_step) step = std::max(step, 1.0);
  t.step = step;
  const int decimals = std::max(0, -int(std::floor(std::log10(step) + 1e-9)));
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1) {
    const double v = k * step;
    t.positions.push_back(v);
    t.labels.push_back(fmt::format("{:.{}f}", std::abs(v) < 0.5 * step ? 0.0 : v, decimals));
  }
  return t;
}

}  // namespace mixstress::render
