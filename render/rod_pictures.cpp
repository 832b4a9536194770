#include "rod_pictures.hpp"

#include "cell_map.hpp"
#include "mixer_view.hpp"
#include "plots.hpp"

namespace mixstress::render {

void write_rod_view(const RodPictureData& d, bool top, const std::string& path) {
  MixerViewOptions o;
  o.cutaway = !top;
  o.base_map = top;
  o.scalar_title = "stress [Pa]";
  MixerView v(d.geometry, o);
  v.set_rods(d.position_m, d.axis, d.radius_m, d.half_length_m, d.largest_stress_Pa);
  v.set_impeller_angle_rad(d.impeller_angle_rad);
  const auto [lo, hi] = robust_range(d.largest_stress_Pa);
  v.set_range(lo, hi);
  v.set_title(top ? "rods from above: each rod's largest stress over the measured revolutions"
                  : "rods (cut away): each rod's largest stress over the measured revolutions");
  v.write_png(path);
}

std::vector<std::string> write_rod_pictures(const RodPictureData& d, const std::string& stem) {
  std::vector<std::string> out{stem + "_rods.png", stem + "_rods_top.png", stem + "_loads.png", stem + "_weibull.png"};
  write_rod_view(d, false, out[0]);
  write_rod_view(d, true, out[1]);
  PlotSpec loads;
  loads.title = "internal loads along the rod (means over rods and samples)";
  loads.x_title = "s / L";
  loads.y_title = "force [N]";
  loads.y_right_title = "moment [N m]";
  loads.series.push_back({"N (axial, > 0 tension)", d.s_over_length, d.axial_N, 0.1, 0.3, 0.8});
  loads.series.push_back({"|V| (shear)", d.s_over_length, d.shear_N, 0.2, 0.6, 0.2});
  loads.series.push_back({"|M_b| (bending)", d.s_over_length, d.bending_Nm, 0.8, 0.2, 0.1, false, true});
  loads.series.push_back({"|T| (twist)", d.s_over_length, d.twist_Nm, 0.6, 0.3, 0.7, false, true});
  write_plot(loads, out[2]);
  PlotSpec w;
  w.title = "Weibull plot of the rod-samples' largest stress (upper tail)";
  w.x_title = "ln(stress / Pa)";
  w.y_title = "ln(-ln(1 - F))";
  w.series.push_back({"rod-samples above the threshold", d.plot_ln_stress, d.plot_ln_ln, 0.1, 0.3, 0.8, true});
  if (!d.fit_ln_stress.empty()) w.series.push_back({"fitted truncated Weibull", d.fit_ln_stress, d.fit_ln_ln, 0.8, 0.2, 0.1});
  write_plot(w, out[3]);
  for (const auto& [map, name] : {std::pair{&d.vessel_map, "_vessel_map.png"}, {&d.base_map, "_base_map.png"}})
    if (!map->values.empty()) {
      out.push_back(stem + name);
      write_grid_map(*map, 1600, 1200, out.back());
    }
  return out;
}

}  // namespace mixstress::render
