#include "static_plot.hpp"

#include <fmt/format.h>

#include "host/errors.hpp"
#include "plots.hpp"

namespace mixstress::render {

void static_profile_plot(const StaticProfile& p, const std::string& path, int width_px, int height_px) {
  if (p.layers.empty()) throw InputError(path + ": the static profile has no layers to plot");
  // Stress on x, height on y: a profile reads as the bed stands.
  const auto series = [&](const std::string& name, auto value, double r, double g, double b, int marker) {
    PlotSeries s{name, {}, {}, r, g, b, false, true};
    s.marker = marker;
    for (const StaticLayer& l : p.layers) s.x.push_back(1e-3 * value(l)), s.y.push_back(0.5e3 * (l.z_bottom_m + l.z_top_m));
    return s;
  };
  PlotSpec spec;
  spec.title = fmt::format("settled bed, impeller at rest: layer sigma_zz ({:g} deg sector centred at {:g} deg, {} instants)", p.sector_deg,
                           p.centre_deg, p.samples);
  spec.x_title = "sigma_zz, compressive [kPa]";
  spec.y_title = "layer mid-height z [mm]";
  spec.width_px = width_px, spec.height_px = height_px;
  spec.y_min = 0, spec.y_max = 1e3 * p.layers.back().z_top_m;  // base to the settled top
  spec.series = {series(
                     "overburden (weight above / pi R^2)", [](const StaticLayer& l) { return l.overburden_Pa; }, 0, 0, 0, 0),
                 series(
                     fmt::format("Janssen (wall friction {:g}, K {:.2f})", p.wall_friction, p.K_janssen),
                     [](const StaticLayer& l) { return l.janssen_Pa; }, 0.55, 0.55, 0.55, 1),
                 series(
                     "full (Love-Weber: normal and tangential)", [](const StaticLayer& l) { return l.sigma_zz_Pa[0]; }, 0.1, 0.3, 0.8, 2),
                 series(
                     "normal-only", [](const StaticLayer& l) { return l.sigma_zz_Pa[1]; }, 0.2, 0.6, 0.2, 3),
                 series(
                     "per-face", [](const StaticLayer& l) { return l.sigma_zz_Pa[2]; }, 0.8, 0.2, 0.1, 4)};
  write_plot(spec, path);
}

}  // namespace mixstress::render
