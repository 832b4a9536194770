#pragma once
// Line and point plots (VTK charts) written as PNG.
#include <cmath>
#include <string>
#include <vector>

namespace mixstress::render {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  double r = 0.1, g = 0.3, b = 0.8;       // colour
  bool points = false;                    // markers instead of a line
  bool markers = false;                   // a line with markers at the points
  bool right_axis = false;                // plotted against the right-hand axis
  std::vector<double> y_low{}, y_high{};  // error bars (empty: none), one per point
  int marker = 0;                         // 0 circle, 1 square, 2 diamond, 3 cross, 4 plus
};

struct PlotSpec {
  std::string title, x_title, y_title, y_right_title;
  std::vector<PlotSeries> series;
  bool log_x = false, log_y = false;
  bool integer_x = false;  // ticks at whole numbers only (counts, such as threads)
  int width_px = 1600, height_px = 1200;
  double y_min = std::nan(""), y_max = std::nan("");  // fixed left axis range when both set
  double y_right_min = std::nan(""), y_right_max = std::nan("");
};

// Series without a name are left out of the legend.
void write_plot(const PlotSpec& spec, const std::string& path);  // InputError if a series is empty or x/y disagree

}  // namespace mixstress::render
