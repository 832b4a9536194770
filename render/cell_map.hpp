#pragma once
// Measurement-cell map: the r-z grid of one measurement system coloured by a
// per-cell value (time-averaged tau_D, or strain per revolution), each cell
// labelled with its number (k + 1) and value; empty cells grey.
#include <string>
#include <vector>

#include "run_data.hpp"

namespace mixstress::render {

enum class CellQuantity { tau_D, strain_per_rev, sqrt_J2 };
CellQuantity parse_cell_quantity(const std::string& s);  // tau_D, strain, sqrt_j2

// Any map of values on a rectangular grid (edges in the units shown),
// row-major from the lowest row; NaN cells are empty (grey).
struct GridMap {
  std::vector<double> x_edges, y_edges, values;
  std::string title, x_title, y_title, bar_title;
  bool cell_labels = true, numbered_cells = false;
};
void write_grid_map(const GridMap& g, int width_px, int height_px, const std::string& path);

void write_cell_map(const SystemResult& m, int system_index, CellQuantity q, int width_px, int height_px, const std::string& path);

}  // namespace mixstress::render
