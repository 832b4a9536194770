// Off-screen rendering of a synthetic scene whose stress field is known: the
// low half (x < 0) must come out blue, the high half (x > 0) red, the blades
// grey, the outside white; the image has the requested size; no DISPLAY.
#include <gtest/gtest.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>

#include <set>

#include "render/mixer_view.hpp"
#include "render/offscreen_window.hpp"
#include "scratch_dir.hpp"
#include "render/stress_measure.hpp"
#include "render/synthetic_bed.hpp"

using namespace mixstress;
using namespace mixstress::render;
namespace fs = std::filesystem;
using mixstress::testing::scratch_dir;

namespace {
// Rendering must not need an X server.
const bool display_unset = [] { return unsetenv("DISPLAY") == 0; }();

struct Rgb {
  int r, g, b;
};
struct Png {
  vtkNew<vtkPNGReader> reader;
  int w = 0, h = 0;
  explicit Png(const std::string& path) {
    reader->SetFileName(path.c_str());
    reader->Update();
    int* d = reader->GetOutput()->GetDimensions();
    w = d[0];
    h = d[1];
  }
  Rgb at(double x, double y) {
    auto* p = static_cast<unsigned char*>(reader->GetOutput()->GetScalarPointer(int(x), int(y), 0));
    return {p[0], p[1], p[2]};
  }
};

}  // namespace

TEST(RenderImage, GlFunctionsComeFromOSMesaAndNoDisplayIsNeeded) {
  EXPECT_TRUE(display_unset);
  EXPECT_EQ(std::getenv("DISPLAY"), nullptr);
  EXPECT_NE(check_gl_binding().find("OSMesa"), std::string::npos);
}

TEST(RenderImage, HalfHighHalfLowFieldGivesRedAndBlueHalves) {
  const fs::path dir = scratch_dir("render_image");
  const MixerGeometry g = MixerGeometry::reference();
  // One layer of 1.5 mm spheres on the base: below the blade top, so the
  // blades show from above.
  const SyntheticBed bed = synthetic_bed(g, 20000, 0.0015);
  std::vector<double> pos, rad, val;
  for (std::size_t i = 0; i < bed.radius_m.size(); ++i)
    if (bed.position_m[3 * i + 2] < 0.002) {
      pos.insert(pos.end(), {bed.position_m[3 * i], bed.position_m[3 * i + 1], bed.position_m[3 * i + 2]});
      rad.push_back(bed.radius_m[i]);
      val.push_back(bed.position_m[3 * i] < 0 ? 10.0 : 1000.0);
    }
  ASSERT_GT(val.size(), 500u);
  MixerViewOptions o;
  o.width_px = 640;
  o.height_px = 480;
  o.camera = CameraPreset::top;
  MixerView view(g, o);
  view.set_particles(pos, rad, val);
  view.set_range(0, 1000);
  view.set_impeller_angle_rad(M_PI / 2);  // blade 1 along +y, blade 2 along -y
  view.set_title("synthetic: x < 0 low, x > 0 high");
  const std::string path = (dir / "halves.png").string();
  view.write_png(path);
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".part"));

  Png png(path);
  ASSERT_EQ(png.w, 640);
  ASSERT_EQ(png.h, 480);
  // Not blank: many distinct colours.
  std::set<int> colours;
  for (int y = 0; y < png.h; y += 7)
    for (int x = 0; x < png.w; x += 7) {
      const Rgb c = png.at(x, y);
      colours.insert(c.r << 16 | c.g << 8 | c.b);
    }
  EXPECT_GT(colours.size(), 50u);

  const double zt = 0.0015;  // sphere tops at 3 mm; sample their middle
  for (double y : {-0.02, 0.0, 0.02}) {
    const auto [lx, ly] = view.pixel_of(-0.025, y, zt);
    const auto [hx, hy] = view.pixel_of(0.025, y, zt);
    // A 3x3 neighbourhood: the gap between spheres must not decide it.
    int low_blue = 0, high_red = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) {
        const Rgb l = png.at(lx + 3 * dx, ly + 3 * dy), h = png.at(hx + 3 * dx, hy + 3 * dy);
        low_blue += l.b > 120 && l.r < 80 && l.g < 80;
        high_red += h.r > 120 && h.b < 80 && h.g < 80;
      }
    EXPECT_GE(low_blue, 5) << "low half at y = " << y;
    EXPECT_GE(high_red, 5) << "high half at y = " << y;
  }
  // Blade 1 at 90 deg: the middle of its centre line, between the middle
  // points of the outline's two sides.
  const auto outline = blade_outline_m(g, 0);
  const std::size_t m = outline.size() / 4, opposite = outline.size() - 1 - m;
  const double bx = 0.5 * (outline[m].first + outline[opposite].first), by = 0.5 * (outline[m].second + outline[opposite].second);
  // Rotate the impeller-frame centroid by 90 deg.
  const auto [px, py] = view.pixel_of(-by, bx, g.blade_top_m);
  const Rgb blade = png.at(px, py);
  EXPECT_LT(std::abs(blade.r - blade.g), 30);
  EXPECT_LT(std::abs(blade.g - blade.b), 40);
  EXPECT_LT(blade.r, 235) << "blade pixel is background white";
  // Outside the vessel (r = 60 mm): white background.
  const auto [ox, oy] = view.pixel_of(-0.06, -0.03, 0);
  const Rgb out = png.at(ox, oy);
  EXPECT_GT(out.r, 245);
  EXPECT_GT(out.g, 245);
  EXPECT_GT(out.b, 245);
}

TEST(RenderImage, RequestedSizeIsKept) {
  const fs::path dir = scratch_dir("render_size");
  MixerViewOptions o;
  o.width_px = 333;
  o.height_px = 211;
  MixerView view(MixerGeometry::reference(), o);
  const SyntheticBed bed = synthetic_bed(MixerGeometry::reference(), 300, 0.002);
  view.set_particles(bed.position_m, bed.radius_m, std::vector<double>(bed.radius_m.size(), 1.0));
  view.set_range(0, 2);
  view.write_png((dir / "size.png").string());
  Png png((dir / "size.png").string());
  EXPECT_EQ(png.w, 333);
  EXPECT_EQ(png.h, 211);
}

TEST(RenderImage, BadSizeAndRangeAreRefused) {
  MixerViewOptions o;
  o.width_px = 0;
  EXPECT_THROW(MixerView(MixerGeometry::reference(), o), InputError);
  MixerView v(MixerGeometry::reference(), MixerViewOptions{});
  EXPECT_THROW(v.set_range(5, 5), InputError);
  EXPECT_THROW(v.set_particles({0, 0}, {0.001}, {1}), InputError);
  // A sphere wider than the annulus between hub and wall: refused, not an
  // endless search for room (render_run --benchmark --particles 1 was).
  EXPECT_THROW(synthetic_bed(MixerGeometry::reference(), 1, 0.05), std::invalid_argument);
  EXPECT_EQ(synthetic_bed(MixerGeometry::reference(), 1, 0.01).radius_m.size(), 1u);
}

TEST(StressMeasure, UniaxialCompression) {
  // sigma = 3000 Pa compression along x over a sphere of r = 1 mm:
  // pressure sigma/3, sqrt(J2) sigma/sqrt(3), von Mises sigma.
  const double r = 0.001, V = 4.0 / 3.0 * M_PI * r * r * r, sigma = 3000;
  const double s[9] = {-sigma * V, 0, 0, 0, 0, 0, 0, 0, 0}, v[3] = {3, 4, 0};
  EXPECT_NEAR(particle_measure(Measure::pressure, s, r, v), sigma / 3, 1e-9);
  EXPECT_NEAR(particle_measure(Measure::sqrt_j2, s, r, v), sigma / std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(particle_measure(Measure::von_mises, s, r, v), sigma, 1e-9);
  EXPECT_NEAR(particle_measure(Measure::speed, s, r, v), 5, 1e-12);
  // An antisymmetric part (a couple) carries no stress of the particle.
  const double a[9] = {0, 2 * V, 0, -2 * V, 0, 0, 0, 0, 0};
  EXPECT_NEAR(particle_measure(Measure::sqrt_j2, a, r, v), 0, 1e-12);
  try {
    parse_measure("tresca");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tresca"), std::string::npos);
  }
}

TEST(RenderImage, CullingHiddenSpheresKeepsThePicture) {
  const fs::path dir = scratch_dir("render_cull");
  const MixerGeometry g = MixerGeometry::reference();
  const SyntheticBed bed = synthetic_bed(g, 30000, 0.0012);
  std::vector<double> v(bed.radius_m.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 1000 * bed.position_m[3 * i + 2] / 0.05 + 300 * std::sin(40 * bed.position_m[3 * i]);
  for (auto cam : {CameraPreset::oblique, CameraPreset::top, CameraPreset::side}) {
    std::size_t drawn[2];
    for (int cull = 0; cull < 2; ++cull) {
      MixerViewOptions o;
      o.width_px = 640;
      o.height_px = 480;
      o.camera = cam;
      o.cull_hidden = cull == 1;
      MixerView view(g, o);
      view.set_particles(bed.position_m, bed.radius_m, v);
      view.set_range(0, 1500);
      view.set_impeller_angle_rad(0.3);
      view.write_png((dir / fmt::format("{}_{}.png", camera_name(cam), cull)).string());
      drawn[cull] = view.particles_drawn();
    }
    EXPECT_EQ(drawn[0], bed.radius_m.size());
    // Obliquely the bed hides most of its particles; straight from the top
    // or side the synthetic lattice has lines of sight through its gaps.
    if (cam == CameraPreset::oblique) {
      EXPECT_LT(drawn[1], drawn[0] / 2) << "the bed hides most of its particles";
    } else EXPECT_LE(drawn[1], drawn[0]);
    Png a((dir / fmt::format("{}_0.png", camera_name(cam))).string()), b((dir / fmt::format("{}_1.png", camera_name(cam))).string());
    int differ = 0;
    for (int y = 0; y < a.h; ++y)
      for (int x = 0; x < a.w; ++x) {
        const Rgb p = a.at(x, y), q = b.at(x, y);
        differ += std::abs(p.r - q.r) > 8 || std::abs(p.g - q.g) > 8 || std::abs(p.b - q.b) > 8;
      }
    EXPECT_LT(differ, a.w * a.h / 1000) << camera_name(cam) << ": " << differ << " pixels differ";
    std::printf("%s: %zu of %zu spheres drawn, %d pixels differ\n", camera_name(cam).c_str(), drawn[1], drawn[0], differ);
  }
}
