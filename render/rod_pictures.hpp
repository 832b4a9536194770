#pragma once
// The pictures of a rod mixer run (scenarios/rod_mixer.cpp passes its data
// in memory): the rods as capsules in the mixer coloured by each rod's
// largest maximum absolute principal stress (cut away, oblique), the same
// seen from above, the loads and moments against s/L, and the Weibull
// probability plot of the rod-samples' largest stresses with the fitted
// line, and the maps of where the high stresses are (vessel, base layer).
#include <string>
#include <vector>

#include "cell_map.hpp"
#include "host/mixer_geometry.hpp"

namespace mixstress::render {

struct RodPictureData {
  MixerGeometry geometry;
  double impeller_angle_rad = 0;
  double radius_m = 0, half_length_m = 0;
  std::vector<double> position_m, axis, largest_stress_Pa;                    // per rod (3, 3, 1)
  std::vector<double> s_over_length, axial_N, shear_N, twist_Nm, bending_Nm;  // per section (means)
  std::vector<double> plot_ln_stress, plot_ln_ln;                             // the Weibull plot's points (host/weibull_fit.hpp)
  std::vector<double> fit_ln_stress, fit_ln_ln;                               // the fitted truncated law's curve in the same coordinates
  GridMap vessel_map, base_map;  // where the high stresses are (host/rod_stress_map.hpp); drawn if they have values
};

// Writes <stem>_rods.png, <stem>_rods_top.png, <stem>_loads.png,
// <stem>_weibull.png, <stem>_vessel_map.png, <stem>_base_map.png; returns
// their paths.
// One view of the rods: cut away and oblique, or from above (`top`).
void write_rod_view(const RodPictureData& d, bool top, const std::string& path);

std::vector<std::string> write_rod_pictures(const RodPictureData& d, const std::string& stem);

}  // namespace mixstress::render
