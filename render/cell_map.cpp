#include "cell_map.hpp"

#include <fmt/format.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCoordinate.h>
#include <vtkDoubleArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>

#include "host/errors.hpp"
#include "mixer_view.hpp"
#include "offscreen_window.hpp"
#include "style.hpp"

namespace mixstress::render {

CellQuantity parse_cell_quantity(const std::string& s) {
  if (s == "tau_D") return CellQuantity::tau_D;
  if (s == "strain") return CellQuantity::strain_per_rev;
  if (s == "sqrt_j2") return CellQuantity::sqrt_J2;
  throw InputError("unknown cell quantity '" + s + "' (choose tau_D, strain or sqrt_j2)");
}

namespace {

struct QuantityNames {
  std::string what, bar_title;
};

QuantityNames names_of(CellQuantity q) {
  if (q == CellQuantity::tau_D) return {"time-averaged tau_D [Pa]", "tau_D [Pa]"};
  if (q == CellQuantity::sqrt_J2) return {"time-averaged sqrt(J2) [Pa]", "sqrt(J2) [Pa]"};
  return {"strain per revolution [-]", "strain per rev [-]"};
}

// The quads of the grid in the plane z = 0 of the scene (the map's units),
// with their values (NaN: empty) and the colour range of the shown ones.
struct CellGrid {
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkDoubleArray> value;
  double lo = 0, hi = 1;
};

void fill_grid(CellGrid& grid, const GridMap& g) {
  const int nx = int(g.x_edges.size()) - 1, ny = int(g.y_edges.size()) - 1;
  vtkNew<vtkPoints> pts;
  for (int row = 0; row <= ny; ++row)
    for (int col = 0; col <= nx; ++col) pts->InsertNextPoint(g.x_edges[std::size_t(col)], g.y_edges[std::size_t(row)], 0);
  vtkNew<vtkCellArray> quads;
  std::vector<double> shown;
  for (int row = 0; row < ny; ++row)
    for (int col = 0; col < nx; ++col) {
      const vtkIdType a = row * (nx + 1) + col;
      const vtkIdType qd[4] = {a, a + 1, a + nx + 2, a + nx + 1};
      quads->InsertNextCell(4, qd);
      const double v = g.values[std::size_t(row) * std::size_t(nx) + std::size_t(col)];
      grid.value->InsertNextValue(std::isfinite(v) ? v : std::nan(""));
      if (std::isfinite(v)) shown.push_back(v);
    }
  grid.poly->SetPoints(pts);
  grid.poly->SetPolys(quads);
  grid.poly->GetCellData()->SetScalars(grid.value);
  if (!shown.empty()) {
    grid.lo = std::min(0.0, *std::min_element(shown.begin(), shown.end()));
    grid.hi = *std::max_element(shown.begin(), shown.end());
    if (!(grid.hi > grid.lo)) grid.hi = grid.lo + 1;
  }
}

void add_grid_actor(vtkRenderer* ren, const CellGrid& grid, vtkLookupTable* lut, int height_px) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(grid.poly);
  mapper->SetLookupTable(lut);
  mapper->SetScalarModeToUseCellData();
  mapper->UseLookupTableScalarRangeOn();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->EdgeVisibilityOn();
  actor->GetProperty()->SetEdgeColor(0.1, 0.1, 0.1);
  actor->GetProperty()->SetLineWidth(float(std::max(1.0, height_px / 600.0)));
  actor->GetProperty()->LightingOff();
  ren->AddActor(actor);
}

// Text at a point of the scene (mm), centred across, in grey level `grey`.
void add_text(vtkRenderer* ren, const std::string& s, double x, double y, int size, bool centre_v, double grey) {
  vtkNew<vtkTextActor> t;
  t->SetInput(s.c_str());
  t->GetTextProperty()->SetFontSize(size);
  t->GetTextProperty()->SetColor(grey, grey, grey);
  t->GetTextProperty()->SetJustificationToCentered();
  if (centre_v) t->GetTextProperty()->SetVerticalJustificationToCentered();
  else t->GetTextProperty()->SetVerticalJustificationToTop();
  t->GetPositionCoordinate()->SetCoordinateSystemToWorld();
  t->GetPositionCoordinate()->SetValue(x, y, 0);
  ren->AddViewProp(t);
}

// Each cell's label (its number k + 1 if asked) and value, or "empty".
void add_cell_labels(vtkRenderer* ren, const CellGrid& grid, const GridMap& g, int height_px) {
  const int nx = int(g.x_edges.size()) - 1, ny = int(g.y_edges.size()) - 1;
  const int font = std::max(8, std::min(height_px / 45, int(0.55 * height_px / std::max(nx, ny) / 3)));
  for (int row = 0; row < ny; ++row)
    for (int col = 0; col < nx; ++col) {
      const std::size_t k = std::size_t(row) * std::size_t(nx) + std::size_t(col), c = std::size_t(col), r = std::size_t(row);
      const double x = 0.5 * (g.x_edges[c] + g.x_edges[c + 1]), y = 0.5 * (g.y_edges[r] + g.y_edges[r + 1]);
      const double v = grid.value->GetValue(vtkIdType(k));
      const std::string head = g.numbered_cells ? fmt::format("{}\n", k + 1) : std::string();
      std::string s = head + (std::isnan(v) ? std::string("empty") : fmt::format("{:.3g}", v));
      // Dark text on the light middle of the map, white on the dark ends.
      const double f = std::isnan(v) ? 0.5 : (v - grid.lo) / (grid.hi - grid.lo);
      const bool light = f > 0.2 && f < 0.8;
      add_text(ren, s, x, y, font, true, light ? 0 : 1);
    }
}

// Edge values along the axes, and the axis names.
void add_axis_labels(vtkRenderer* ren, const GridMap& g, int height_px) {
  const double r0 = g.x_edges.front(), r1 = g.x_edges.back(), z0 = g.y_edges.front(), z1 = g.y_edges.back();
  const double pad = 0.03 * std::max(r1 - r0, z1 - z0);
  const int small = std::max(8, height_px / 60);
  for (double x : g.x_edges) add_text(ren, fmt::format("{:.3g}", x), x, z0 - pad * 0.4, small, false, 0);
  for (double y : g.y_edges) add_text(ren, fmt::format("{:.3g}", y), r0 - 1.8 * pad, y, small, true, 0);
  add_text(ren, g.x_title, 0.5 * (r0 + r1), z0 - 2.2 * pad, small, false, 0);
  add_text(ren, g.y_title, r0 - 1.8 * pad, z1 + 1.6 * pad, small, true, 0);
}

void place_camera(vtkRenderer* ren, const GridMap& g, int width_px, int height_px) {
  const double r0 = g.x_edges.front(), r1 = g.x_edges.back(), z0 = g.y_edges.front(), z1 = g.y_edges.back();
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  const double cx = 0.5 * (r0 + r1), cy = 0.5 * (z0 + z1);
  cam->SetFocalPoint(cx, cy, 0);
  cam->SetPosition(cx, cy, 100);
  cam->SetViewUp(0, 1, 0);
  const double aspect = double(width_px) / height_px;
  // Grid plus labels in ~75 % of the height, left of the scalar bar.
  cam->SetParallelScale(std::max(0.5 * (z1 - z0), 0.5 * (r1 - r0) / (0.7 * aspect)) / 0.72);
  cam->SetWindowCenter(0.12, 0.02);
  ren->ResetCameraClippingRange();
}

}  // namespace

void write_grid_map(const GridMap& g, int width_px, int height_px, const std::string& path) {
  if (g.x_edges.size() < 2 || g.y_edges.size() < 2 || g.values.size() != (g.x_edges.size() - 1) * (g.y_edges.size() - 1))
    throw InputError(fmt::format("map '{}': {} x {} edges but {} values", g.title, g.x_edges.size(), g.y_edges.size(), g.values.size()));
  OffscreenWindow win(width_px, height_px);
  vtkNew<vtkRenderer> ren;
  ren->SetBackground(1, 1, 1);
  win.window()->AddRenderer(ren);

  CellGrid grid;
  fill_grid(grid, g);
  vtkNew<vtkLookupTable> lut;
  style_lut(lut);
  lut->SetTableRange(grid.lo, grid.hi);
  add_grid_actor(ren, grid, lut, height_px);
  if (g.cell_labels) add_cell_labels(ren, grid, g, height_px);
  add_axis_labels(ren, g, height_px);

  vtkNew<vtkTextActor> title;
  style_title(title, height_px);
  title->SetInput(g.title.c_str());
  ren->AddViewProp(title);
  vtkNew<vtkScalarBarActor> bar;
  style_scalar_bar(bar, lut, g.bar_title, auto_label_format(grid.lo, grid.hi), height_px);
  ren->AddViewProp(bar);
  place_camera(ren, g, width_px, height_px);
  win.write_png(path);
}

void write_cell_map(const SystemResult& m, int system_index, CellQuantity q, int width_px, int height_px, const std::string& path) {
  const std::vector<double>& src = q == CellQuantity::tau_D     ? m.cell_tau_D_Pa
                                   : q == CellQuantity::sqrt_J2 ? m.cell_sqrt_J2_Pa
                                                                : m.cell_strain_per_rev;
  const QuantityNames names = names_of(q);
  if (src.size() != m.cells())
    throw InputError(fmt::format("measurement system {}: {} cells but {} values", system_index, m.cells(), src.size()));
  GridMap g;
  for (double r : m.system.r_edges()) g.x_edges.push_back(r * 1e3);
  for (double z : m.system.z_edges()) g.y_edges.push_back(z * 1e3);
  for (std::size_t k = 0; k < src.size(); ++k) g.values.push_back(m.cell_particles_mean[k] > 0 ? src[k] : std::nan(""));
  g.x_title = "r [mm]", g.y_title = "z [mm]", g.bar_title = names.bar_title;
  g.numbered_cells = true;
  g.title = fmt::format(
      "theta_sec = {:.3g} deg (centred at {:.3g} deg), n_d = {} ({}x{} cells), {:.3g} deg intervals\n"
      "{}; W(I=1) = {:.3g} %, N_p,ave = {:.3g} particles per cell",
      m.system.sector_deg, m.system.centre_deg, m.system.divisions, m.system.divisions, m.system.divisions, 360.0 / m.intervals, names.what,
      m.W_one_revolution_percent, m.particles_per_cell_mean);
  write_grid_map(g, width_px, height_px, path);
}

}  // namespace mixstress::render
