// rod_mixer's pictures and report page at the end of a run (render/), kept
// apart from the run itself (rod_mixer.cpp).
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "host/errors.hpp"
#include "host/git_revision.hpp"
#include "host/machine.hpp"
#include "host/rod_mixer_run.hpp"
#include "host/run_file.hpp"
#include "host/rod_run_summary.hpp"
#include "host/rod_stress_map.hpp"
#include "host/rod_stress_report.hpp"
#include "host/weibull_fit.hpp"
#include "render/html_page.hpp"
#include "render/rod_pictures.hpp"
#include "render/rod_report.hpp"
#include "render/run_report.hpp"
#include "scenarios/rod_mixer_cli.hpp"

namespace mixstress::rod_mixer_cli {

// The run's pictures (render/rod_pictures.hpp) into --pictures, their files
// in `files`; false after a failure, named on stderr (the run file holds the
// data).
bool draw_pictures(const Options& o, Sim& sim, int body, const RodMixerRunState& st, const RodStressSummary& sum,
                   std::vector<std::string>& files) {
  try {
    render::RodPictureData d;
    d.geometry = o.c.geometry;
    d.impeller_angle_rad = sim.bodies()[std::size_t(body)].angle_rad;
    d.radius_m = o.c.radius_m();
    d.half_length_m = o.c.half_length_m();
    std::map<std::int32_t, double> largest;
    for (const RodStressPeak& k : st.sampler.peaks) largest[k.rod_id] = std::max(largest[k.rod_id], k.stress_Pa);
    for (std::size_t i = 0; i < sim.particles.size(); ++i) {
      const Vec3<double> x = sim.particles.position[i], e = body_axis(sim.particles.orientation[i]);
      d.position_m.insert(d.position_m.end(), {x.x, x.y, x.z});
      d.axis.insert(d.axis.end(), {e.x, e.y, e.z});
      d.largest_stress_Pa.push_back(largest[sim.particles.id[i]]);
    }
    const RodStressSampler& s = st.sampler;
    for (std::size_t j = 0; j < std::size_t(s.settings().sections); ++j) {
      d.s_over_length.push_back(s.mean(s.s_over_length_sum, j));
      d.axial_N.push_back(s.mean(s.axial_sum_N, j));
      d.shear_N.push_back(s.mean(s.shear_sum_N, j));
      d.twist_Nm.push_back(s.mean(s.twist_sum_Nm, j));
      d.bending_Nm.push_back(s.mean(s.bending_sum_Nm, j));
    }
    std::vector<double> peak;
    for (const RodStressPeak& k : s.peaks) peak.push_back(k.stress_Pa);
    for (const WeibullPlotPoint& p : weibull_plot_points(peak, sum.weibull.threshold)) {
      d.plot_ln_stress.push_back(p.ln_x);
      d.plot_ln_ln.push_back(p.ln_ln);
    }
    if (sum.weibull.shape_k > 0 && !d.plot_ln_stress.empty())
      for (int k = 1; k <= 60; ++k) {
        const double x = sum.weibull.threshold + (std::exp(d.plot_ln_stress.back()) - sum.weibull.threshold) *
                                                     std::pow(k / 60.0, 3);  // dense near the threshold, where the curve is steep
        d.fit_ln_stress.push_back(std::log(x));
        d.fit_ln_ln.push_back(weibull_plot_curve(sum.weibull, x));
      }
    const auto grid = [&](const RodStressMap& m, const std::string& what) {
      render::GridMap g;
      g.x_edges = m.x_edges, g.y_edges = m.y_edges, g.values = m.high_fraction();
      for (double& v : g.values) v *= 100;
      g.x_title = m.x_name, g.y_title = m.y_name, g.bar_title = "above the tail [%]";
      g.title = fmt::format(
          "{}: per cent of the rod-samples in each bin above the tail threshold ({:.4g} Pa; {:.3g} % of all)\n"
          "grey: fewer than 50 rod-samples",
          what, sum.weibull.threshold, 100 * (1 - o.c.tail_quantile));
      g.cell_labels = m.nx() * m.ny() <= 200;
      return g;
    };
    const double tail = sum.weibull.threshold;
    d.vessel_map = grid(vessel_stress_map(s.peaks, st.places, tail, o.c.geometry, o.c.diameter_m), "vessel map, r-z (all angles)");
    d.base_map = grid(base_stress_map(s.peaks, st.places, tail, o.c.geometry, o.c.diameter_m),
                      "base layer (rod centres below one diameter): angle ahead of the blade - r");
    std::filesystem::create_directories(o.pictures);  // (checked at start-up, made now: check_picture_folder)
    const std::string stem = (std::filesystem::path(o.pictures) / std::filesystem::path(o.output).stem()).string();
    files = render::write_rod_pictures(d, stem);
    for (const std::string& p : files) std::printf("picture: %s\n", p.c_str());
    return true;
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rod_mixer: error: the pictures could not be drawn: %s\n", e.what());
    return false;
  }
}

// The run's page (render/rod_report.hpp) beside the run file; false after a
// failure, named on stderr.
bool write_report(const Options& o, const RodRunSummary& head, const std::string& tables, const std::vector<std::string>& pictures) {
  try {
    render::RodReportData d{o.output, render::rod_headline(head), tables, pictures, {}};
    d.provenance = {{"version", kVersion},
                    {"git revision", git_revision()},
                    {"build type", MIXSTRESS_BUILD_TYPE},
                    {"threads", std::to_string(omp_get_max_threads())},
                    {"machine", machine_description()},
                    {"run key", rod_mixer_run_key(o.c)}};
    render::write_rod_report(d, render::default_report_path(o.output));
    std::printf("report: %s\n", render::default_report_path(o.output).c_str());
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rod_mixer: error: the report could not be written: %s\n", e.what());
    return false;
  }
}

}  // namespace mixstress::rod_mixer_cli
