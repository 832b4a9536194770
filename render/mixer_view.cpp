#include "mixer_view.hpp"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCapsuleSource.h>
#include <vtkGlyph3DMapper.h>
#include <vtkTransform.h>
#include <vtkTransformPolyDataFilter.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLookupTable.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkOpenGLSphereMapper.h>
#include <vtkPlane.h>
#include <vtkPointData.h>
#include <vtkPointGaussianMapper.h>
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
#include "occlusion.hpp"
#include "offscreen_window.hpp"
#include "scene_parts.hpp"
#include "style.hpp"

namespace mixstress::render {

CameraPreset parse_camera(const std::string& s) {
  if (s == "oblique") return CameraPreset::oblique;
  if (s == "top") return CameraPreset::top;
  if (s == "side") return CameraPreset::side;
  throw InputError("unknown camera preset '" + s + "' (choose oblique, top or side)");
}
std::string camera_name(CameraPreset c) { return c == CameraPreset::oblique ? "oblique" : c == CameraPreset::top ? "top" : "side"; }

std::pair<double, double> robust_range(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {0, 1};
  auto at = [&](double q) {
    const std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
  };
  double lo = at(0.01), hi = at(0.99);
  if (!(hi > lo)) {
    lo = *std::min_element(v.begin(), v.end());
    hi = *std::max_element(v.begin(), v.end());
  }
  if (!(hi > lo)) hi = lo + (lo == 0 ? 1 : std::abs(lo) * 0.01);
  return {lo, hi};
}

struct MixerView::Impl {
  MixerGeometry g;
  MixerViewOptions o;
  OffscreenWindow window;
  vtkNew<vtkRenderer> ren;
  vtkNew<vtkPolyData> particles;
  vtkNew<vtkLookupTable> lut;
  vtkNew<vtkActor> particle_actor, impeller_actor;
  vtkNew<vtkTextActor> title;
  vtkNew<vtkScalarBarActor> bar;
  double view_height_m = -1;
  bool camera_set = false, dirty = false;
  std::vector<double> pos, rad, val;  // the particles kept after the cut-away, before culling
  std::vector<double> axis;           // rods: their unit axes (3 per kept rod)
  bool rods = false;
  std::size_t drawn = 0;

  Impl(const MixerGeometry& geom, const MixerViewOptions& opt) : g(geom), o(opt), window(opt.width_px, opt.height_px) {}

  void build_walls() {
    const double R = g.vessel_radius_m, H = view_height_m;
    const bool half = o.cutaway;
    const double a0 = half ? 0 : 0, a1 = half ? M_PI : 2 * M_PI;
    auto add = [&](vtkPolyData* p, double r, double gr, double b, double opacity, double line_px) {
      vtkNew<vtkPolyDataMapper> m;
      m->SetInputData(p);
      m->ScalarVisibilityOff();
      vtkNew<vtkActor> a;
      a->SetMapper(m);
      a->GetProperty()->SetColor(r, gr, b);
      a->GetProperty()->SetOpacity(opacity);
      if (line_px > 0) a->GetProperty()->SetLineWidth(float(line_px));
      ren->AddActor(a);
    };
    const double line_px = std::max(1.0, o.height_px / 500.0);
    if (o.base_map) {
      add(arc_line_m(R, 0, 0, 2 * M_PI), 0.2, 0.2, 0.2, 1, 1.5 * line_px);
    } else {
      add(cylinder_m(R, 0, H, a0, a1, false), 0.6, 0.7, 0.85, 0.18, 0);
      add(disc_m(R, 0, a0, a1), 0.6, 0.7, 0.85, 0.25, 0);
      add(arc_line_m(R, 0, a0, a1), 0.25, 0.3, 0.4, 1, line_px);
      add(arc_line_m(R, H, a0, a1), 0.25, 0.3, 0.4, 1, line_px);
    }
    vtkNew<vtkPolyDataMapper> im;
    im->SetInputData(impeller_m(g, o.base_map ? g.blade_top_m : std::min(g.shaft_top_m, H + 0.25 * R)));
    im->ScalarVisibilityOff();
    if (o.cutaway) {  // the impeller is cut by the same plane as the bed (y = 0, lab frame)
      vtkNew<vtkPlane> cut;
      cut->SetOrigin(0, 0, 0);
      cut->SetNormal(0, 1, 0);
      im->AddClippingPlane(cut);
    }
    impeller_actor->SetMapper(im);
    impeller_actor->GetProperty()->SetColor(0.55, 0.56, 0.6);
    impeller_actor->GetProperty()->SetSpecular(0.4);
    impeller_actor->GetProperty()->SetSpecularPower(30);
    ren->AddActor(impeller_actor);
  }

  void upload();  // the particles that may show, into the VTK poly data
  void set_camera() {
    vtkCamera* cam = ren->GetActiveCamera();
    const double R = g.vessel_radius_m, H = view_height_m;
    const double fz = 0.45 * H;
    CameraPreset c = o.base_map ? CameraPreset::top : o.camera;
    cam->SetFocalPoint(0, 0, fz);
    if (c == CameraPreset::top) {
      cam->SetPosition(0, 0, fz + 10 * R);
      cam->SetViewUp(0, 1, 0);
      cam->ParallelProjectionOn();
    } else if (c == CameraPreset::side) {
      cam->SetPosition(0, -10 * R, fz);
      cam->SetViewUp(0, 0, 1);
      cam->ParallelProjectionOn();
    } else {
      const double az = -65 * M_PI / 180, el = 32 * M_PI / 180;
      cam->SetPosition(10 * R * std::cos(el) * std::cos(az), 10 * R * std::cos(el) * std::sin(az), fz + 10 * R * std::sin(el));
      cam->SetViewUp(0, 0, 1);
      cam->SetViewAngle(30);
    }
    double b[6] = {-R, R, -R, R, 0, H};
    ren->ResetCamera(b);
    // Fill about 85 % of the height and leave the right-hand strip to the
    // scalar bar (the scene is shifted left by a tenth of the width).
    const double aspect = double(o.width_px) / o.height_px;
    if (c == CameraPreset::top) cam->SetParallelScale(std::max(R, R / aspect * 1.25) / 0.88);
    else if (c == CameraPreset::side) cam->SetParallelScale(std::max(0.5 * H, R / aspect * 1.25) / 0.8);
    else cam->Zoom(1.2);
    cam->SetWindowCenter(0.16, 0);
    ren->ResetCameraClippingRange(b);
    camera_set = true;
  }
};

MixerView::MixerView(const MixerGeometry& g, const MixerViewOptions& o) : impl_(std::make_unique<Impl>(g, o)) {
  Impl& m = *impl_;
  m.window.window()->AddRenderer(m.ren);
  m.ren->SetBackground(1, 1, 1);
  style_lut(m.lut);
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToFloat();
  m.particles->SetPoints(pts);
  if (o.point_gaussian) {
    vtkNew<vtkPointGaussianMapper> pm;
    pm->SetInputData(m.particles);
    pm->SetScaleArray("radius_m");
    pm->SetScaleFactor(1.0);
    pm->EmissiveOff();
    // Sphere splat: discard outside the disc, shade by the fake normal's z.
    pm->SetSplatShaderCode(
        "//VTK::Color::Impl\n"
        "float r2 = dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy);\n"
        "if (r2 > 1.0) { discard; }\n"
        "float nz = sqrt(1.0 - r2);\n"
        "diffuseColor *= nz; ambientColor *= (0.5 + 0.5 * nz);\n");
    pm->SetLookupTable(m.lut);
    pm->SetScalarModeToUsePointData();
    pm->ScalarVisibilityOn();
    pm->UseLookupTableScalarRangeOn();
    m.particle_actor->SetMapper(pm);
  } else {
    vtkNew<vtkOpenGLSphereMapper> sm;
    sm->SetInputData(m.particles);
    sm->SetScaleArray("radius_m");
    sm->SetLookupTable(m.lut);
    sm->SetScalarModeToUsePointData();
    sm->ScalarVisibilityOn();
    sm->UseLookupTableScalarRangeOn();
    m.particle_actor->SetMapper(sm);
  }
  m.particle_actor->GetProperty()->SetAmbient(0.3);
  m.particle_actor->GetProperty()->SetDiffuse(0.75);
  m.ren->AddActor(m.particle_actor);
  style_title(m.title, o.height_px);
  m.ren->AddViewProp(m.title);
  style_scalar_bar(m.bar, m.lut, o.scalar_title, o.label_format, o.height_px);
  m.ren->AddViewProp(m.bar);
}

MixerView::~MixerView() = default;

void MixerView::set_view_height_m(double h) {
  if (impl_->view_height_m > 0) return;
  impl_->view_height_m = std::max(h, impl_->g.blade_top_m + 0.1 * impl_->g.vessel_radius_m);
  impl_->build_walls();
}

void MixerView::set_particles(const std::vector<double>& position_m, const std::vector<double>& radius_m,
                              const std::vector<double>& value) {
  Impl& m = *impl_;
  const std::size_t n = radius_m.size();
  if (position_m.size() != 3 * n || value.size() != n)
    throw InputError("particle arrays disagree: " + std::to_string(position_m.size()) + " coordinates, " + std::to_string(n) + " radii, " +
                     std::to_string(value.size()) + " values");
  double top = 0;
  m.pos.clear();
  m.rad.clear();
  m.val.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = &position_m[3 * i];
    top = std::max(top, p[2] + radius_m[i]);
    if (m.o.cutaway && p[1] < 0) continue;
    m.pos.insert(m.pos.end(), p, p + 3);
    m.rad.push_back(radius_m[i]);
    m.val.push_back(value[i]);
  }
  m.dirty = true;
  set_view_height_m(top + 0.1 * m.g.vessel_radius_m);
}

void MixerView::set_rods(const std::vector<double>& position_m, const std::vector<double>& axis, double radius_m, double half_length_m,
                         const std::vector<double>& value) {
  Impl& m = *impl_;
  const std::size_t n = value.size();
  if (position_m.size() != 3 * n || axis.size() != 3 * n)
    throw InputError("rod arrays disagree: " + std::to_string(position_m.size()) + " coordinates, " + std::to_string(axis.size()) +
                     " axis components, " + std::to_string(n) + " values");
  if (!m.rods) {
    // The capsule along x (vtkCapsuleSource's axis is y), which the mapper
    // turns onto each rod's axis.
    vtkNew<vtkCapsuleSource> capsule;
    capsule->SetRadius(radius_m);
    capsule->SetCylinderLength(2 * half_length_m);
    capsule->SetThetaResolution(16);
    capsule->SetPhiResolution(8);
    vtkNew<vtkTransform> turn;
    turn->RotateZ(-90);
    vtkNew<vtkTransformPolyDataFilter> along_x;
    along_x->SetInputConnection(capsule->GetOutputPort());
    along_x->SetTransform(turn);
    vtkNew<vtkGlyph3DMapper> gm;
    gm->SetInputData(m.particles);
    gm->SetSourceConnection(along_x->GetOutputPort());
    gm->SetOrientationArray("axis");
    gm->SetOrientationModeToDirection();
    gm->ScalingOff();
    gm->SetLookupTable(m.lut);
    gm->SetScalarModeToUsePointData();
    gm->ScalarVisibilityOn();
    gm->UseLookupTableScalarRangeOn();
    m.particle_actor->SetMapper(gm);
    m.rods = true;
  }
  double top = 0;
  m.pos.clear();
  m.rad.clear();
  m.val.clear();
  m.axis.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = &position_m[3 * i];
    top = std::max(top, p[2] + radius_m + half_length_m);
    if (m.o.cutaway && p[1] < 0) continue;
    m.pos.insert(m.pos.end(), p, p + 3);
    m.axis.insert(m.axis.end(), &axis[3 * i], &axis[3 * i] + 3);
    m.rad.push_back(radius_m + half_length_m);  // the bounding sphere (not culled: rods are not spheres)
    m.val.push_back(value[i]);
  }
  m.dirty = true;
  set_view_height_m(top + 0.1 * m.g.vessel_radius_m);
}

void MixerView::Impl::upload() {
  std::vector<std::uint8_t> keep;
  if (o.cull_hidden && !rods) {
    vtkCamera* cam = ren->GetActiveCamera();
    const double aspect = double(o.width_px) / o.height_px;
    CameraProjection c{};
    vtkMatrix4x4* clip = cam->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
    vtkMatrix4x4* view = cam->GetViewTransformMatrix();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        c.world_to_clip[4 * i + j] = clip->GetElement(i, j);
        c.world_to_view[4 * i + j] = view->GetElement(i, j);
      }
    c.proj_yy = cam->GetProjectionTransformMatrix(aspect, -1, 1)->GetElement(1, 1);
    c.width_px = o.width_px;
    c.height_px = o.height_px;
    keep = visible_spheres(pos, rad, c);
  }
  const std::size_t n = rad.size();
  vtkPoints* pts = particles->GetPoints();
  pts->SetNumberOfPoints(vtkIdType(n));
  vtkNew<vtkFloatArray> va, ra;
  va->SetName("value");
  ra->SetName("radius_m");
  va->SetNumberOfTuples(vtkIdType(n));
  ra->SetNumberOfTuples(vtkIdType(n));
  vtkIdType k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep.empty() && !keep[i]) continue;
    pts->SetPoint(k, &pos[3 * i]);
    va->SetValue(k, float(val[i]));
    ra->SetValue(k, float(rad[i]));
    ++k;
  }
  pts->SetNumberOfPoints(k);
  va->SetNumberOfTuples(k);
  ra->SetNumberOfTuples(k);
  // One vertex cell per particle, built as the two arrays a cell array is.
  vtkNew<vtkIdTypeArray> offsets, conn;
  offsets->SetNumberOfValues(k + 1);
  conn->SetNumberOfValues(k);
  for (vtkIdType i = 0; i <= k; ++i) offsets->SetValue(i, i);
  for (vtkIdType i = 0; i < k; ++i) conn->SetValue(i, i);
  vtkNew<vtkCellArray> verts;
  verts->SetData(offsets, conn);
  particles->SetVerts(verts);
  particles->GetPointData()->SetScalars(va);
  particles->GetPointData()->AddArray(ra);
  if (rods) {
    vtkNew<vtkFloatArray> ax;
    ax->SetName("axis");
    ax->SetNumberOfComponents(3);
    ax->SetNumberOfTuples(k);
    for (vtkIdType i = 0; i < k; ++i)
      ax->SetTuple3(i, axis[3 * std::size_t(i)], axis[3 * std::size_t(i) + 1], axis[3 * std::size_t(i) + 2]);
    particles->GetPointData()->AddArray(ax);
  }
  pts->Modified();
  particles->Modified();
  drawn = std::size_t(k);
  dirty = false;
}

void MixerView::set_impeller_angle_rad(double a) { impl_->impeller_actor->SetOrientation(0, 0, a * 180 / M_PI); }

void MixerView::set_range(double lo, double hi) {
  if (!(hi > lo)) throw InputError("colour range [" + std::to_string(lo) + ", " + std::to_string(hi) + "] is empty");
  if (impl_->o.log_colour) {
    if (!(lo > 0)) throw InputError("a logarithmic colour range needs a positive low end, not " + std::to_string(lo));
    impl_->lut->SetScaleToLog10();
  }
  impl_->lut->SetTableRange(lo, hi);
}

void MixerView::set_title(const std::string& t) { impl_->title->SetInput(t.c_str()); }
std::size_t MixerView::particles_drawn() const { return impl_->drawn; }
OffscreenWindow& MixerView::window() { return impl_->window; }

std::pair<double, double> MixerView::pixel_of(double x_m, double y_m, double z_m) {
  if (!impl_->camera_set) impl_->set_camera();
  impl_->ren->SetWorldPoint(x_m, y_m, z_m, 1);
  impl_->ren->WorldToDisplay();
  const double* d = impl_->ren->GetDisplayPoint();
  return {d[0], d[1]};
}

void MixerView::write_png(const std::string& path) {
  if (impl_->view_height_m <= 0) set_view_height_m(impl_->g.blade_top_m);
  if (!impl_->camera_set) impl_->set_camera();
  if (impl_->dirty) impl_->upload();
  impl_->window.write_png(path);
}

}  // namespace mixstress::render
