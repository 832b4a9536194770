#pragma once
// The settled bed against its weight (agitated_bed --static-check,
// host/static_stress.hpp) as a plot: each layer's cell-averaged sigma_zz by
// every stress estimator, the overburden and Janssen's solution, against
// the layer's mid-height.
#include <string>

#include "host/static_stress.hpp"

namespace mixstress::render {

// InputError (and no file) for a profile without layers.
void static_profile_plot(const StaticProfile& p, const std::string& path, int width_px = 1600, int height_px = 1200);

}  // namespace mixstress::render
