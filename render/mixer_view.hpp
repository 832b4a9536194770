#pragma once
// The mixer view: particles as sphere impostors coloured by a scalar, the
// vessel as a translucent cylinder (or only its back half, cut away), the
// impeller and shaft opaque at their true angle, a scalar bar with units and
// a title. The same object redraws frame after frame (a movie) with only the
// particles, the angle and the title changed. The base-layer map is the same
// scene seen from above with the vessel as an outline.
#include <memory>
#include <string>
#include <vector>

#include "host/mixer_geometry.hpp"

namespace mixstress::render {

enum class CameraPreset { oblique, top, side };
CameraPreset parse_camera(const std::string& s);  // InputError naming s
std::string camera_name(CameraPreset c);

struct MixerViewOptions {
  int width_px = 1600, height_px = 1200;
  CameraPreset camera = CameraPreset::oblique;
  bool cutaway = false;         // drop the particles and vessel half with y < 0 (towards the oblique/side camera)
  bool base_map = false;        // top view, parallel projection, vessel drawn as its outline
  bool point_gaussian = false;  // vtkPointGaussianMapper instead of vtkOpenGLSphereMapper
  std::string scalar_title = "sqrt(J2) [Pa]";
  std::string label_format = "%.3g";
  bool log_colour = false;
  bool cull_hidden = true;  // send only the spheres that may show (render/occlusion.hpp); same picture, less fill
                            // logarithmic colour scale (heavy-tailed stresses); the range must be positive
};

class OffscreenWindow;

class MixerView {
 public:
  MixerView(const MixerGeometry& g, const MixerViewOptions& o);
  ~MixerView();
  // position_m: 3n; radius_m, value: n. The vessel is drawn up to view_height_m
  // (fixed by the first call when not set: highest particle top + 10 % of R).
  void set_particles(const std::vector<double>& position_m, const std::vector<double>& radius_m, const std::vector<double>& value);
  // Rods (sphero-cylinders) instead: centres (3n), unit axes (3n) and a
  // value each, drawn as capsules of one radius and half length (of the
  // axis segment) by a glyph mapper; the cut-away drops those centred at
  // y < 0. Replaces the spheres for the life of the view.
  void set_rods(const std::vector<double>& position_m, const std::vector<double>& axis, double radius_m, double half_length_m,
                const std::vector<double>& value);
  void set_view_height_m(double h);
  void set_impeller_angle_rad(double a);
  void set_range(double lo, double hi);
  void set_title(const std::string& t);
  std::size_t particles_drawn() const;  // sent to the GPU in the last picture (after cut-away and culling)
  void write_png(const std::string& path);
  OffscreenWindow& window();  // timings of the last picture
  // Pixel (from the lower left, as in the PNG read back by VTK) where a
  // world point appears; valid once the camera is placed (after write_png).
  std::pair<double, double> pixel_of(double x_m, double y_m, double z_m);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Blade b's outline in the impeller frame (closed polygon, m): from the
// numbers add_mixer builds the wall piece from (blade_layout,
// host/mixer_geometry.hpp).
std::vector<std::pair<double, double>> blade_outline_m(const MixerGeometry& g, int b);

// Colour range of a set of values: [1st, 99th] percentile (a few contacts at
// the walls would otherwise squash the whole bed into one colour).
std::pair<double, double> robust_range(std::vector<double> v);

}  // namespace mixstress::render
