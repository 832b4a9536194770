// The trade study's Pareto plot (declared in pictures.hpp): what each
// variant's answer costs against how far it is from the reference's.
#include <fmt/format.h>

#include <filesystem>

#include "csv_table.hpp"
#include "pictures.hpp"
#include "plots.hpp"

namespace mixstress::render {

// One point per variant (its own colour and marker, named in the legend):
// the largest relative error of W(I=1) over the measurement systems [%]
// against the wall time per measured revolution, the reference at no error.
void pareto_plot(const std::string& csv, const PictureSettings& s, const std::string& path) {
  static const double colours[][3] = {{0.1, 0.3, 0.8}, {0.8, 0.2, 0.1}, {0.1, 0.6, 0.2}, {0.6, 0.2, 0.7},
                                      {0.9, 0.6, 0.0}, {0.0, 0.6, 0.7}, {0.5, 0.3, 0.1}, {0.4, 0.4, 0.4}};
  const CsvTable t = read_csv(csv, {"W_max_rel_err", "wall_s_per_rev"}, {"variant"});
  const auto err = t.numbers("W_max_rel_err"), wall = t.numbers("wall_s_per_rev");
  const auto& names = t.columns.at("variant");
  PlotSpec spec;
  spec.title = "Trade study: error in W(I=1) against cost (" + std::filesystem::path(csv).filename().string() + ")";
  spec.x_title = "wall time per measured revolution [s]";
  spec.y_title = "largest relative error of W(I=1) over the measurement systems [%]";
  spec.width_px = s.width_px;
  spec.height_px = s.height_px;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (!std::isfinite(err[k]) || !std::isfinite(wall[k])) continue;
    if (names[k] == "reference") {
      spec.series.push_back({"reference (no error)", {wall[k]}, {0.0}, 0.3, 0.3, 0.3});
      spec.series.back().points = true;
      continue;
    }
    const int c = int(k) % 8;
    PlotSeries p{names[k], {wall[k]}, {100 * err[k]}, colours[c][0], colours[c][1], colours[c][2]};
    p.points = true;
    p.marker = int(k);
    spec.series.push_back(p);
  }
  if (spec.series.empty()) throw InputError(csv + ": no variant with a finite error and wall time");
  write_plot(spec, path);
}

}  // namespace mixstress::render
