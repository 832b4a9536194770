#pragma once
// Small polygonal pieces of the mixer scene (VTK poly data, metres).
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <utility>
#include <vector>

#include "host/mixer_geometry.hpp"

namespace mixstress::render {

// Cylinder surface r between angles a0..a1 (rad) and heights z0..z1; caps
// (discs) only make sense for a full turn.
vtkSmartPointer<vtkPolyData> cylinder_m(double r, double z0, double z1, double a0, double a1, bool caps, int segments = 96);
// Flat (half-)disc at height z.
vtkSmartPointer<vtkPolyData> disc_m(double r, double z, double a0, double a1, int segments = 96);
// Circle arc at height z as a polyline.
vtkSmartPointer<vtkPolyData> arc_line_m(double r, double z, double a0, double a1, int segments = 96);
// The impeller in its own frame: hub, blades and the shaft up to shaft_top_m.
vtkSmartPointer<vtkPolyData> impeller_m(const MixerGeometry& g, double shaft_top_m);
// Blade b as a closed prism (band around its centre line).
vtkSmartPointer<vtkPolyData> blade_m(const MixerGeometry& g, int b);

}  // namespace mixstress::render
