// Plot ticks (render/ticks.hpp): steps of 1, 2 or 5 times a power of ten,
// 4 to 8 ticks over any range, labels with the decimals of the step.
#include <gtest/gtest.h>

#include <cmath>

#include "render/ticks.hpp"

namespace mixstress::render {
namespace {

bool one_two_five(double step) {
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  return std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 || std::abs(mantissa - 5) < 1e-9;
}

TEST(Ticks, OneTwoFiveStepsAndFewTicksOverAnyRange) {
  for (double lo : {-1.27, -0.3, 0.0, 1e-5, 3.0, 12345.0})
    for (double span : {1e-6, 2.3e-4, 0.017, 0.3, 1.0, 7.0, 64.0, 1e6}) {
      const Ticks t = nice_ticks(lo, lo + span, 8);
      ASSERT_FALSE(t.positions.empty()) << lo << " " << span;
      EXPECT_TRUE(one_two_five(t.step)) << t.step;
      EXPECT_GE(t.positions.size(), 3u) << lo << " " << span;
      EXPECT_LE(t.positions.size(), 8u) << lo << " " << span;
      for (double p : t.positions) {
        EXPECT_GE(p, lo - 1e-9 * span);
        EXPECT_LE(p, lo + span + 1e-9 * span);
        EXPECT_NEAR(p / t.step, std::round(p / t.step), 1e-6 * (1 + std::abs(p / t.step)));  // on the step's grid
      }
    }
}

TEST(Ticks, LabelsCarryTheStepsDecimals) {
  const Ticks w = nice_ticks(0.0171, 0.0236, 8);  // W in percent: steps of 0.001
  EXPECT_DOUBLE_EQ(w.step, 0.001);
  EXPECT_EQ(w.labels.front(), "0.018");
  EXPECT_EQ(w.labels.back(), "0.023");
  const Ticks t = nice_ticks(-0.32, 0.05, 8);  // torque [N m]: steps of 0.05, zero printed as 0.00
  EXPECT_DOUBLE_EQ(t.step, 0.05);
  EXPECT_EQ(t.labels.front(), "-0.30");
  EXPECT_EQ(t.labels.back(), "0.05");
  EXPECT_NE(std::find(t.labels.begin(), t.labels.end(), "0.00"), t.labels.end());
}

TEST(Ticks, CountsTickAtWholeNumbersAndEmptyRangesHaveNone) {
  const Ticks threads = nice_ticks(0.94, 2.06, 8, true);
  EXPECT_EQ(threads.labels, (std::vector<std::string>{"1", "2"}));
  EXPECT_TRUE(nice_ticks(1, 1).positions.empty());
  EXPECT_TRUE(nice_ticks(2, 1).positions.empty());
  EXPECT_TRUE(nice_ticks(0, std::nan("")).positions.empty());
  EXPECT_TRUE(nice_ticks(0, INFINITY).positions.empty());
}

}  // namespace
}  // namespace mixstress::render
