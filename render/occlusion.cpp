#include "occlusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mixstress::render {

namespace {
struct Disc {
  double x_px, y_px, r_px, depth, near_depth;  // centre, radius, centre depth, depth of the nearest point
  bool ok;
};
Disc project(const CameraProjection& c, const double* p, double r) {
  const double* M = c.world_to_clip;
  const double* V = c.world_to_view;
  const double cx = M[0] * p[0] + M[1] * p[1] + M[2] * p[2] + M[3];
  const double cy = M[4] * p[0] + M[5] * p[1] + M[6] * p[2] + M[7];
  const double cw = M[12] * p[0] + M[13] * p[1] + M[14] * p[2] + M[15];
  const double zv = V[8] * p[0] + V[9] * p[1] + V[10] * p[2] + V[11];
  Disc d{};
  d.depth = -zv;
  d.near_depth = d.depth - r;
  d.ok = cw > 0 && d.near_depth > 0;
  if (!d.ok) return d;
  d.x_px = (cx / cw + 1) * 0.5 * c.width_px;
  d.y_px = (cy / cw + 1) * 0.5 * c.height_px;
  d.r_px = r * c.proj_yy * 0.5 * c.height_px / cw;
  return d;
}
}  // namespace

std::vector<std::uint8_t> visible_spheres(const std::vector<double>& position_m, const std::vector<double>& radius_m,
                                          const CameraProjection& cam, int tile_px) {
  const std::size_t n = radius_m.size();
  std::vector<std::uint8_t> keep(n, 1);
  const int tw = (cam.width_px + tile_px - 1) / tile_px, th = (cam.height_px + tile_px - 1) / tile_px;
  std::vector<float> occ(std::size_t(tw) * th, std::numeric_limits<float>::infinity());
  std::vector<Disc> discs(n);
  // Off-axis a sphere projects to a slightly larger ellipse: shrink the
  // occluding disc and grow the tested square.
  const double inner = 0.9, outer = 1.15;
  for (std::size_t i = 0; i < n; ++i) {
    Disc& d = discs[i];
    d = project(cam, &position_m[3 * i], radius_m[i]);
    if (!d.ok) continue;
    const double ri = inner * d.r_px;
    const int i0 = std::max(0, int(std::floor((d.x_px - ri) / tile_px))), i1 = std::min(tw - 1, int(std::floor((d.x_px + ri) / tile_px)));
    const int j0 = std::max(0, int(std::floor((d.y_px - ri) / tile_px))), j1 = std::min(th - 1, int(std::floor((d.y_px + ri) / tile_px)));
    for (int j = j0; j <= j1; ++j)
      for (int t = i0; t <= i1; ++t) {
        // Tile inside the disc if its farthest corner is.
        const double fx = std::max(std::abs(t * tile_px - d.x_px), std::abs((t + 1) * tile_px - d.x_px));
        const double fy = std::max(std::abs(j * tile_px - d.y_px), std::abs((j + 1) * tile_px - d.y_px));
        if (fx * fx + fy * fy > ri * ri) continue;
        // (One pixel per tile: the buffer is the image's own grid.)
        float& o = occ[std::size_t(j) * tw + t];
        o = std::min(o, float(d.depth));
      }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Disc& d = discs[i];
    if (!d.ok) continue;  // behind or at the camera: keep (never culled wrongly)
    const double ro = outer * d.r_px + 1;
    const int i0 = int(std::floor((d.x_px - ro) / tile_px)), i1 = int(std::floor((d.x_px + ro) / tile_px));
    const int j0 = int(std::floor((d.y_px - ro) / tile_px)), j1 = int(std::floor((d.y_px + ro) / tile_px));
    if (i1 < 0 || j1 < 0 || i0 >= tw || j0 >= th) {
      keep[i] = 0;  // entirely off screen
      continue;
    }
    if (i0 < 0 || j0 < 0 || i1 >= tw || j1 >= th) continue;  // crosses the image edge: keep
    bool hidden = true;
    for (int j = j0; j <= j1 && hidden; ++j)
      for (int t = i0; t <= i1; ++t) {
        // Tiles that touch the (grown) disc: nearest point within ro.
        const double nx = std::max({0.0, t * tile_px - d.x_px, d.x_px - (t + 1) * tile_px});
        const double ny = std::max({0.0, j * tile_px - d.y_px, d.y_px - (j + 1) * tile_px});
        if (nx * nx + ny * ny > ro * ro) continue;
        if (!(occ[std::size_t(j) * tw + t] < float(d.near_depth))) {
          hidden = false;
          break;
        }
      }
    if (hidden) keep[i] = 0;
  }
  return keep;
}

}  // namespace mixstress::render
