// The static check's plot (render/static_plot.hpp): every series of a
// profile is drawn in its colour; a profile without layers is refused and
// leaves no file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "host/errors.hpp"
#include "png_check.hpp"
#include "render/static_plot.hpp"
#include "scratch_dir.hpp"

namespace mixstress {
namespace {

const bool display_unset = [] { return unsetenv("DISPLAY") == 0; }();

StaticProfile three_layers() {
  StaticProfile p;
  p.sector_deg = 90, p.centre_deg = 45, p.wall_friction = 0.5, p.K_janssen = 0.8, p.samples = 20;
  for (int k = 0; k < 3; ++k) {
    StaticLayer l;
    l.z_bottom_m = 0.01 * k, l.z_top_m = 0.01 * (k + 1);
    l.overburden_Pa = 300 - 100 * k, l.janssen_Pa = 200 - 60 * k;
    l.sigma_zz_Pa = {280.0 - 95 * k, 275.0 - 95 * k, 220.0 - 70 * k};
    p.layers.push_back(l);
  }
  return p;
}

TEST(StaticPlot, DrawsEverySeries) {
  ASSERT_TRUE(display_unset);
  const auto dir = testing::scratch_dir("static_plot");
  const auto png = dir / "static_profile.png";
  render::static_profile_plot(three_layers(), png.string(), 640, 480);
  testing::expect_png(png, 640, 480);
  // full (blue), normal-only (green), per-face (red), Janssen (grey).
  EXPECT_GT(testing::count_pixels(png, [](int r, int g, int b) { return b > 150 && r < 90 && g < 120; }), 20);
  EXPECT_GT(testing::count_pixels(png, [](int r, int g, int b) { return g > 120 && r < 90 && b < 90; }), 20);
  EXPECT_GT(testing::count_pixels(png, [](int r, int g, int b) { return r > 150 && g < 90 && b < 90; }), 20);
  EXPECT_GT(testing::count_pixels(png, [](int r, int g, int b) { return r > 120 && r < 160 && r == g && g == b; }), 20);
}

TEST(StaticPlot, NoLayersIsRefused) {
  const auto dir = testing::scratch_dir("static_plot_empty");
  StaticProfile p = three_layers();
  p.layers.clear();
  EXPECT_THROW(render::static_profile_plot(p, (dir / "x.png").string()), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

}  // namespace
}  // namespace mixstress
