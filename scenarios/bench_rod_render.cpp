// bench_rod_render: how long the rods' pictures take (render/rod_pictures):
// N rods at random in the rod mixer's vessel (no physics: overlaps do not
// matter to the renderer), each view drawn --repeats times; prints the
// wall time of each. The figures go to docs/performance.md.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "host/command_line.hpp"
#include "host/random.hpp"
#include "host/rod_mixer.hpp"
#include "render/rod_pictures.hpp"

using namespace mixstress;

int main(int argc, char** argv) {
  CLI::App app{"bench_rod_render: wall time of the rod mixer's rod pictures (capsule glyphs, off-screen)"};
  int rods = 10000, repeats = 3;
  double aspect_ratio = 3;
  std::string dir = "bench_rod_render";
  add_number(app, "--rods", rods, "rods drawn", NumberRule{1, 1e7, true, false, ""})->capture_default_str();
  add_number(app, "--aspect-ratio", aspect_ratio, "rod length / diameter [-]", NumberRule{1, 20, false, false, ""})->capture_default_str();
  add_number(app, "--repeats", repeats, "times each view is drawn", NumberRule{1, 100, true, false, ""})->capture_default_str();
  app.add_option("--dir", dir, "folder of the pictures")->capture_default_str();
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  RodMixerConfig c;
  c.aspect_ratio = aspect_ratio;
  render::RodPictureData d;
  d.geometry = c.geometry;
  d.radius_m = c.radius_m();
  d.half_length_m = c.half_length_m();
  // A bed of solid fraction ~0.5 above the blades, rods in the annulus.
  const double R = c.geometry.vessel_radius_m - c.rod_length_m() / 2, r_in = c.geometry.shaft_radius_m + c.rod_length_m() / 2;
  const double H = rods * capsule_volume(c.radius_m(), c.half_length_m()) / (0.5 * M_PI * (R * R - r_in * r_in));
  SplitMix64 rng(7);
  for (int i = 0; i < rods; ++i) {
    const double rho = std::sqrt(rng.uniform(r_in * r_in, R * R)), th = rng.uniform(0, 2 * M_PI);
    const double ez = rng.uniform(-1, 1), ph = rng.uniform(0, 2 * M_PI), s = std::sqrt(1 - ez * ez);
    d.position_m.insert(d.position_m.end(),
                        {rho * std::cos(th), rho * std::sin(th), c.geometry.blade_top_m + c.rod_length_m() / 2 + rng.uniform(0, H)});
    d.axis.insert(d.axis.end(), {s * std::cos(ph), s * std::sin(ph), ez});
    d.largest_stress_Pa.push_back(std::exp(rng.uniform(5, 9)));
  }
  std::filesystem::create_directories(dir);
  std::printf("bench_rod_render: %d rods of AR %g in the vessel, bed %.3g mm high\n", rods, aspect_ratio, H * 1e3);
  for (bool top : {false, true}) {
    double best = 1e30, sum = 0;
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      render::write_rod_view(d, top, (std::filesystem::path(dir) / (top ? "rods_top.png" : "rods.png")).string());
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      best = std::min(best, s), sum += s;
    }
    std::printf("  %-24s best %.3f s, mean %.3f s of %d (1600 x 1200 PNG, OSMesa)\n", top ? "rods from above" : "rods cut away, oblique",
                best, sum / repeats, repeats);
  }
  return 0;
}
