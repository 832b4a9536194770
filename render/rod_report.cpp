#include "rod_report.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "host/text_file.hpp"
#include "host/weibull_fit.hpp"
#include "html_page.hpp"

namespace mixstress::render {

namespace fs = std::filesystem;

namespace {

// What each picture of write_rod_pictures shows, by the end of its name.
std::string caption_of(const std::string& file) {
  static const std::pair<const char*, const char*> captions[] = {
      {"_rods.png", "The rods, cut away, coloured by each rod's largest maximum absolute principal stress"},
      {"_rods_top.png", "The rods from above"},
      {"_loads.png", "Internal loads and moments against s/L (means over rod-samples)"},
      {"_weibull.png", "Weibull probability plot of the upper tail, with the fit"},
      {"_vessel_map.png", "Where the high stresses are: r-z map of the vessel"},
      {"_base_map.png", "Where the high stresses are: the base layer, angle ahead of the blade against r"}};
  for (const auto& [end, caption] : captions)
    if (file.size() >= std::string(end).size() && file.compare(file.size() - std::string(end).size(), std::string::npos, end) == 0)
      return caption;
  return fs::path(file).filename().string();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> rod_headline(const RodRunSummary& s) {
  const auto pa = [](double v) { return fmt::format("{:.4g} Pa", v); };
  return {
      {"rods; rod-samples", fmt::format("{}; {}", s.rods, s.rod_samples)},
      {"largest stress per rod-sample: mean", pa(s.mean_Pa)},
      {"largest stress per rod-sample: 99th percentile", pa(s.p99_Pa)},
      {"largest stress of any rod-sample", pa(s.max_Pa)},
      {"at the centre-plane: mean; 99th percentile", pa(s.centre_mean_Pa) + "; " + pa(s.centre_p99_Pa)},
      {"rod-samples whose largest stress is at the centre-plane", fmt::format("{:.1f} %", 100 * s.centre_peak_fraction)},
      {"Weibull tail: threshold; shape k; scale",
       weibull_at_bound(s.weibull_shape)
           ? fmt::format("{}; NO FIT (the shape reached its search bound, {:g}: the tail is not a Weibull tail)",
                         pa(s.weibull_threshold_Pa), s.weibull_shape)
           : fmt::format("{}; {:.3g}; {}", pa(s.weibull_threshold_Pa), s.weibull_shape, pa(s.weibull_scale_Pa))},
      {"Weibull fit: Kolmogorov-Smirnov bootstrap p", fmt::format("{:.3g}", s.weibull_ks_p)},
      {"where the largest sits", fmt::format("s/L = {:.3f}, r = {:.4g} mm, z = {:.4g} mm, {:.3g} deg ahead of a blade", s.max_s_over_L,
                                             s.max_r_m * 1e3, s.max_z_m * 1e3, s.max_ahead_deg)},
      {"of the tail: in the base layer; in front of a blade; in the outer third",
       fmt::format("{:.1f} %; {:.1f} %; {:.1f} %", 100 * s.base_high, 100 * s.front_high, 100 * s.outer_high)},
      {"mean impeller torque", fmt::format("{:.5g} N m", s.mean_torque_Nm)},
      {"measured revolutions; wall time per revolution", fmt::format("{:.3g}; {:.1f} s", s.measured_revolutions, s.wall_s_per_revolution)}};
}

void write_rod_report(const RodReportData& d, const std::string& report_path) {
  HtmlPage page("Rod mixer: " + fs::path(d.run_file).filename().string());
  page.heading("The answer: stresses in the rods");
  std::vector<std::vector<std::string>> rows;
  for (const auto& [what, value] : d.headline) rows.push_back({what, value});
  page.table({"quantity", "value"}, rows);
  const fs::path page_dir = fs::absolute(fs::path(report_path)).lexically_normal().parent_path();
  std::vector<HtmlPage::Figure> figs;
  for (const auto& p : d.pictures)
    if (fs::exists(p)) figs.push_back({fs::absolute(p).lexically_normal().lexically_relative(page_dir).generic_string(), caption_of(p)});
  if (figs.empty()) page.paragraph("No pictures were drawn (--no-pictures, or they failed: see the run's messages).", "warning");
  page.figures(figs);
  page.heading("The run's tables");
  page.preformatted(d.tables);
  page.heading("Provenance");
  rows.clear();
  for (const auto& [what, value] : d.provenance) rows.push_back({what, value});
  page.table({}, rows);
  write_text_file(report_path, page.str());
}

}  // namespace mixstress::render
