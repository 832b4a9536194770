#include "plots.hpp"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>

#include "host/errors.hpp"
#include "offscreen_window.hpp"
#include "ticks.hpp"

namespace mixstress::render {

namespace {

void check_series(const PlotSpec& spec) {
  if (spec.series.empty()) throw InputError("plot '" + spec.title + "' has no series");
  for (const auto& s : spec.series)
    if (s.x.empty() || s.x.size() != s.y.size())
      throw InputError("plot '" + spec.title + "': series '" + s.name + "' has " + std::to_string(s.x.size()) + " x and " +
                       std::to_string(s.y.size()) + " y values");
}

int marker_style(int m) {
  static const int styles[] = {vtkPlotPoints::CIRCLE, vtkPlotPoints::SQUARE, vtkPlotPoints::DIAMOND, vtkPlotPoints::CROSS,
                               vtkPlotPoints::PLUS};
  return styles[((m % 5) + 5) % 5];
}

vtkPlot* add_xy(vtkChartXY* chart, const std::vector<double>& xs, const std::vector<double>& ys, const PlotSeries& s, bool points) {
  vtkNew<vtkTable> t;
  vtkNew<vtkDoubleArray> x, y;
  x->SetName("x");
  y->SetName(s.name.c_str());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    x->InsertNextValue(xs[i]);
    y->InsertNextValue(ys[i]);
  }
  t->AddColumn(x);
  t->AddColumn(y);
  vtkPlot* p = chart->AddPlot(points ? vtkChart::POINTS : vtkChart::LINE);
  p->SetInputData(t, 0, 1);
  p->SetColor(static_cast<unsigned char>(255 * s.r), static_cast<unsigned char>(255 * s.g), static_cast<unsigned char>(255 * s.b), 255);
  p->SetLegendVisibility(!s.name.empty());
  if (s.right_axis) chart->SetPlotCorner(p, 1);
  return p;
}

// Adds one series as a line (or points, or both), with its error bars as
// short vertical lines; true if it is on the right axis.
bool add_series(vtkChartXY* chart, const PlotSeries& s, int height_px) {
  const bool points = s.points || s.x.size() < 2;  // a line needs two points
  vtkPlot* p = add_xy(chart, s.x, s.y, s, points);
  p->SetWidth(float(std::max(1.5, height_px / 400.0)));
  if (points || s.markers)
    if (auto* pp = vtkPlotPoints::SafeDownCast(p)) {
      pp->SetMarkerStyle(marker_style(s.marker));
      pp->SetMarkerSize(float(std::max(6.0, height_px / 100.0)));
    }
  PlotSeries bar = s;
  bar.name.clear();
  for (std::size_t i = 0; i < s.y_low.size() && i < s.y_high.size() && i < s.x.size(); ++i)
    add_xy(chart, {s.x[i], s.x[i]}, {s.y_low[i], s.y_high[i]}, bar, false)->SetWidth(float(std::max(1.0, height_px / 600.0)));
  return s.right_axis;
}

void style_axis(vtkAxis* a, const std::string& title, int font) {
  a->SetTitle(title);
  a->GetTitleProperties()->SetFontSize(font);
  a->GetTitleProperties()->BoldOff();
  a->GetLabelProperties()->SetFontSize(font);
}

// Axis ranges padded around the data, so points at the extremes (or a
// single point) are not drawn on the frame. Fixed ranges of the spec win.
void pad_axis(vtkAxis* a, const PlotSpec& spec, bool use_right, bool x, bool log) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& s : spec.series) {
    if (!x && s.right_axis != use_right) continue;
    for (const auto* values : {&s.x, &s.y, &s.y_low, &s.y_high}) {
      if (x != (values == &s.x)) continue;
      for (double v : *values)
        if (std::isfinite(v) && (!log || v > 0)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
    }
  }
  if (!(hi >= lo)) return;
  if (log) {
    const double f = hi > lo ? std::pow(hi / lo, 0.06) : 1.5;
    lo /= f;
    hi *= f;
  } else {
    const double d = hi > lo ? 0.06 * (hi - lo) : (lo != 0 ? 0.1 * std::abs(lo) : 1);
    lo -= d;
    hi += x ? d : 3 * d;  // room for the legend above the data
  }
  a->SetBehavior(vtkAxis::FIXED);
  a->SetRange(lo, hi);
}

// 1-2-5 ticks over the axis's range (a log axis keeps VTK's decades).
void nice_axis_ticks(vtkAxis* a, bool integer) {
  if (a->GetLogScale()) return;
  const Ticks t = nice_ticks(a->GetMinimum(), a->GetMaximum(), 8, integer);
  if (t.positions.empty()) return;
  vtkNew<vtkDoubleArray> at;
  vtkNew<vtkStringArray> labels;
  for (std::size_t i = 0; i < t.positions.size(); ++i) {
    at->InsertNextValue(t.positions[i]);
    labels->InsertNextValue(t.labels[i]);
  }
  a->SetCustomTickPositions(at, labels);
}

void set_axes(vtkChartXY* chart, const PlotSpec& spec, bool right, int font) {
  pad_axis(chart->GetAxis(vtkAxis::BOTTOM), spec, false, true, spec.log_x);
  pad_axis(chart->GetAxis(vtkAxis::LEFT), spec, false, false, spec.log_y);
  pad_axis(chart->GetAxis(vtkAxis::RIGHT), spec, true, false, false);
  style_axis(chart->GetAxis(vtkAxis::BOTTOM), spec.x_title, font);
  style_axis(chart->GetAxis(vtkAxis::LEFT), spec.y_title, font);
  if (spec.log_x) chart->GetAxis(vtkAxis::BOTTOM)->SetLogScale(true);
  if (spec.log_y) chart->GetAxis(vtkAxis::LEFT)->SetLogScale(true);
  if (std::isfinite(spec.y_min) && std::isfinite(spec.y_max)) {
    chart->GetAxis(vtkAxis::LEFT)->SetBehavior(vtkAxis::FIXED);
    chart->GetAxis(vtkAxis::LEFT)->SetRange(spec.y_min, spec.y_max);
  }
  if (right) {
    style_axis(chart->GetAxis(vtkAxis::RIGHT), spec.y_right_title, font);
    if (std::isfinite(spec.y_right_min) && std::isfinite(spec.y_right_max)) {
      chart->GetAxis(vtkAxis::RIGHT)->SetBehavior(vtkAxis::FIXED);
      chart->GetAxis(vtkAxis::RIGHT)->SetRange(spec.y_right_min, spec.y_right_max);
    }
  }
  nice_axis_ticks(chart->GetAxis(vtkAxis::BOTTOM), spec.integer_x);
  nice_axis_ticks(chart->GetAxis(vtkAxis::LEFT), false);
  if (right) {
    nice_axis_ticks(chart->GetAxis(vtkAxis::RIGHT), false);
    chart->GetAxis(vtkAxis::RIGHT)->SetTickLength(0);  // a tick left of a right-hand label reads as a minus sign
  }
}

}  // namespace

void write_plot(const PlotSpec& spec, const std::string& path) {
  check_series(spec);
  OffscreenWindow win(spec.width_px, spec.height_px);
  vtkNew<vtkContextView> view;
  view->SetRenderWindow(win.window());
  view->GetRenderer()->SetBackground(1, 1, 1);
  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  const int big = std::max(10, spec.height_px / 40), small = std::max(8, spec.height_px / 55);
  chart->SetTitle(spec.title);
  chart->GetTitleProperties()->SetFontSize(big);
  bool right = false;
  for (const auto& s : spec.series)
    if (add_series(chart, s, spec.height_px)) right = true;
  set_axes(chart, spec, right, small);
  chart->SetShowLegend(std::count_if(spec.series.begin(), spec.series.end(), [](const PlotSeries& p) { return !p.name.empty(); }) > 1);
  chart->GetLegend()->GetLabelProperties()->SetFontSize(small);
  win.write_png(path);
}

}  // namespace mixstress::render
