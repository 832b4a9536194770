#pragma once
// Conservative occlusion culling of spheres for one camera: a dense bed
// hides most of its particles, and the impostors write their depth, so the
// renderer cannot reject hidden fragments early; sending only the spheres
// that may show cuts the fill cost several times. A coarse depth buffer (one
// value per tile of pixels) takes, from every sphere, its centre depth over
// the tiles its disc covers completely (the front surface there is nearer
// than the centre); a sphere is dropped only if every tile of its bounding
// square holds something nearer than its nearest point. The picture is the
// same with or without it (tests/test_render_image.cpp).
#include <cstdint>
#include <vector>

namespace mixstress::render {

struct CameraProjection {
  double world_to_clip[16];  // row-major, clip = M (x, y, z, 1)
  double world_to_view[16];  // row-major; the camera looks along -z
  double proj_yy;            // projection's (1, 1) entry: pixel radius = r proj_yy (h/2) / w_clip
  int width_px, height_px;
};

// position_m: 3n, radius_m: n. Returns 1 for the spheres to draw.
std::vector<std::uint8_t> visible_spheres(const std::vector<double>& position_m, const std::vector<double>& radius_m,
                                          const CameraProjection& cam, int tile_px = 1);

}  // namespace mixstress::render
