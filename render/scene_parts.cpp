#include "scene_parts.hpp"

#include <vtkAppendPolyData.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyDataNormals.h>

#include <cmath>

#include "mixer_view.hpp"

namespace mixstress::render {

namespace {
// Centre line of blade b in the impeller frame: samples (x, y) and unit
// normals across the blade, from the numbers add_mixer builds its wall
// piece from (blade_layout).
struct CentreLine {
  std::vector<double> x, y, nx, ny;
  double half_thickness_m = 0;
};
CentreLine blade_centre_line(const MixerGeometry& g, int b, int samples = 48) {
  CentreLine c;
  const BladeLayout l = blade_layout(g, b);
  c.half_thickness_m = l.half_thickness_m;
  if (l.shape == BladeShape::flat) {
    for (int k = 0; k <= 1; ++k) {
      const double u = k == 0 ? l.u_start_m : l.u_end_m;
      c.x.push_back(u * std::cos(l.turn_rad));
      c.y.push_back(u * std::sin(l.turn_rad));
      c.nx.push_back(-std::sin(l.turn_rad));
      c.ny.push_back(std::cos(l.turn_rad));
    }
    return c;
  }
  const double a0 = l.a_start_rad, a1 = l.a_end_rad;
  for (int k = 0; k <= samples; ++k) {
    const double a = a0 + (a1 - a0) * k / samples;
    c.nx.push_back(std::sin(a));
    c.ny.push_back(std::cos(a));
    c.x.push_back(l.centre_x_m + l.arc_radius_m * std::sin(a));
    c.y.push_back(l.centre_y_m + l.arc_radius_m * std::cos(a));
  }
  return c;
}

vtkSmartPointer<vtkPolyData> with_normals(vtkPolyData* p) {
  vtkNew<vtkPolyDataNormals> n;
  n->SetInputData(p);
  n->SetFeatureAngle(40);
  n->SplittingOn();
  n->ConsistencyOn();
  n->Update();
  return n->GetOutput();
}
}  // namespace

std::vector<std::pair<double, double>> blade_outline_m(const MixerGeometry& g, int b) {
  const CentreLine c = blade_centre_line(g, b);
  const double h = c.half_thickness_m;
  std::vector<std::pair<double, double>> out;
  for (std::size_t k = 0; k < c.x.size(); ++k) out.emplace_back(c.x[k] + h * c.nx[k], c.y[k] + h * c.ny[k]);
  for (std::size_t k = c.x.size(); k-- > 0;) out.emplace_back(c.x[k] - h * c.nx[k], c.y[k] - h * c.ny[k]);
  return out;
}

vtkSmartPointer<vtkPolyData> blade_m(const MixerGeometry& g, int b) {
  const CentreLine c = blade_centre_line(g, b);
  const double h = c.half_thickness_m, z[2] = {g.blade_bottom_m, g.blade_top_m};
  vtkNew<vtkPoints> pts;
  const vtkIdType n = vtkIdType(c.x.size());
  // Point 4k + 2s + t: sample k, side s (0 inner, 1 outer), height t.
  for (vtkIdType k = 0; k < n; ++k)
    for (int s = 0; s < 2; ++s)
      for (int t = 0; t < 2; ++t) {
        const double off = s == 0 ? -h : h;
        pts->InsertNextPoint(c.x[k] + off * c.nx[k], c.y[k] + off * c.ny[k], z[t]);
      }
  auto id = [](vtkIdType k, int s, int t) { return 4 * k + 2 * s + t; };
  vtkNew<vtkCellArray> polys;
  for (vtkIdType k = 0; k + 1 < n; ++k) {
    for (int t = 0; t < 2; ++t) {  // caps
      const vtkIdType q[4] = {id(k, 0, t), id(k + 1, 0, t), id(k + 1, 1, t), id(k, 1, t)};
      polys->InsertNextCell(4, q);
    }
    for (int s = 0; s < 2; ++s) {  // faces
      const vtkIdType q[4] = {id(k, s, 0), id(k + 1, s, 0), id(k + 1, s, 1), id(k, s, 1)};
      polys->InsertNextCell(4, q);
    }
  }
  for (vtkIdType k : {vtkIdType(0), n - 1}) {  // end faces
    const vtkIdType q[4] = {id(k, 0, 0), id(k, 1, 0), id(k, 1, 1), id(k, 0, 1)};
    polys->InsertNextCell(4, q);
  }
  vtkNew<vtkPolyData> p;
  p->SetPoints(pts);
  p->SetPolys(polys);
  return with_normals(p);
}

vtkSmartPointer<vtkPolyData> cylinder_m(double r, double z0, double z1, double a0, double a1, bool caps, int segments) {
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> polys;
  for (int k = 0; k <= segments; ++k) {
    const double a = a0 + (a1 - a0) * k / segments;
    pts->InsertNextPoint(r * std::cos(a), r * std::sin(a), z0);
    pts->InsertNextPoint(r * std::cos(a), r * std::sin(a), z1);
  }
  for (int k = 0; k < segments; ++k) {
    const vtkIdType q[4] = {2 * k, 2 * k + 2, 2 * k + 3, 2 * k + 1};
    polys->InsertNextCell(4, q);
  }
  if (caps) {
    const vtkIdType c0 = pts->InsertNextPoint(0, 0, z0), c1 = pts->InsertNextPoint(0, 0, z1);
    for (int k = 0; k < segments; ++k) {
      const vtkIdType b[3] = {c0, 2 * k + 2, 2 * k}, t[3] = {c1, 2 * k + 1, 2 * k + 3};
      polys->InsertNextCell(3, b);
      polys->InsertNextCell(3, t);
    }
  }
  vtkNew<vtkPolyData> p;
  p->SetPoints(pts);
  p->SetPolys(polys);
  return with_normals(p);
}

vtkSmartPointer<vtkPolyData> disc_m(double r, double z, double a0, double a1, int segments) {
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> polys;
  const vtkIdType c = pts->InsertNextPoint(0, 0, z);
  for (int k = 0; k <= segments; ++k) {
    const double a = a0 + (a1 - a0) * k / segments;
    pts->InsertNextPoint(r * std::cos(a), r * std::sin(a), z);
  }
  for (int k = 0; k < segments; ++k) {
    const vtkIdType t[3] = {c, k + 1, k + 2};
    polys->InsertNextCell(3, t);
  }
  vtkNew<vtkPolyData> p;
  p->SetPoints(pts);
  p->SetPolys(polys);
  return p;
}

vtkSmartPointer<vtkPolyData> arc_line_m(double r, double z, double a0, double a1, int segments) {
  vtkNew<vtkPoints> pts;
  vtkNew<vtkCellArray> lines;
  lines->InsertNextCell(segments + 1);
  for (int k = 0; k <= segments; ++k) {
    const double a = a0 + (a1 - a0) * k / segments;
    lines->InsertCellPoint(pts->InsertNextPoint(r * std::cos(a), r * std::sin(a), z));
  }
  vtkNew<vtkPolyData> p;
  p->SetPoints(pts);
  p->SetLines(lines);
  return p;
}

vtkSmartPointer<vtkPolyData> impeller_m(const MixerGeometry& g, double shaft_top_m) {
  vtkNew<vtkAppendPolyData> all;
  if (g.hub_radius_m > 0) all->AddInputData(cylinder_m(g.hub_radius_m, g.blade_bottom_m, g.blade_top_m, 0, 2 * M_PI, true, 48));
  if (shaft_top_m > g.shaft_bottom_m) all->AddInputData(cylinder_m(g.shaft_radius_m, g.shaft_bottom_m, shaft_top_m, 0, 2 * M_PI, true, 48));
  for (int b = 0; b < g.blade_count; ++b) all->AddInputData(blade_m(g, b));
  all->Update();
  return all->GetOutput();
}

}  // namespace mixstress::render
