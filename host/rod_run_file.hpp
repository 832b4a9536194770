#pragma once
// The run file of a rod mixer run (HDF5) and its XDMF sidecar: the report
// as text; /rod_stress: a row per rod and sample (peaks, float, columns
// named in peaks_columns), the profile against s/L, the mean stress map (section x
// angle), the Weibull fit; /torque per sample; /rods_final: the rods at the
// end (centre, axis, half length, radius, id, and each rod's largest stress
// over the run), which the sidecar shows to ParaView as points with the
// axis a vector (a Glyph of cylinders along it, scaled by the length, draws
// the rods; colour by largest_stress_Pa).
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "hdf5_file.hpp"
#include "rod_mixer_run.hpp"
#include "rod_run_summary.hpp"
#include "rod_stress_map.hpp"
#include "rod_stress_report.hpp"
#include "run_file.hpp"

namespace mixstress {

// How the sidecar starts (a file that does, is ours to replace).
inline constexpr const char* kRodXdmfHead = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n<Grid Name=\"rods\">";

namespace detail {
template <class Sim>
void write_rods_final(h5::File& f, const Sim& sim, const RodMixerRunState& st) {
  const auto& p = sim.particles;
  const std::size_t n = p.size();
  std::map<std::int32_t, double> largest;
  for (const RodStressPeak& k : st.sampler.peaks) largest[k.rod_id] = std::max(largest[k.rod_id], k.stress_Pa);
  std::vector<double> x, e, a, r, s;
  std::vector<std::int32_t> id;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3<double> c = cast<double>(p.position[i]), ax = cast<double>(body_axis(p.orientation[i]));
    x.insert(x.end(), {c.x, c.y, c.z});
    e.insert(e.end(), {ax.x, ax.y, ax.z});
    a.push_back(double(p.half_length[i]));
    r.push_back(double(p.radius[i]));
    id.push_back(p.id[i]);
    s.push_back(largest.count(p.id[i]) ? largest[p.id[i]] : 0.0);
  }
  f.group("/rods_final");
  f.write("/rods_final/position_m", x.data(), n, 3);
  f.write("/rods_final/axis", e.data(), n, 3);
  f.write("/rods_final/half_length_m", a);
  f.write("/rods_final/radius_m", r);
  f.write("/rods_final/id", id);
  f.write("/rods_final/largest_stress_Pa", s);
}

inline void write_rods_xdmf(const std::string& part_path, const std::string& h5name, std::size_t n, double time_s) {
  std::ofstream x(part_path);
  x << kRodXdmfHead;
  x << fmt::format("<Time Value=\"{}\"/>\n<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\"/>\n", time_s, n);
  x << fmt::format(
      "<Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"{} 3\" NumberType=\"Float\" Precision=\"8\" "
      "Format=\"HDF\">{}:/rods_final/position_m</DataItem></Geometry>\n",
      n, h5name);
  for (auto [name, dims] : {std::pair{"axis", 3}, {"half_length_m", 1}, {"radius_m", 1}, {"largest_stress_Pa", 1}})
    x << fmt::format(
        "<Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\"><DataItem Dimensions=\"{}{}\" NumberType=\"Float\" "
        "Precision=\"8\" Format=\"HDF\">{}:/rods_final/{}</DataItem></Attribute>\n",
        name, dims == 3 ? "Vector" : "Scalar", n, dims == 1 ? "" : " 3", h5name, name);
  x << fmt::format(
      "<Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"{}\" NumberType=\"Int\" Precision=\"4\" "
      "Format=\"HDF\">{}:/rods_final/id</DataItem></Attribute>\n",
      n, h5name);
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
  run_file_detail::close_sidecar(x, part_path);
}
inline void write_stress_map(h5::File& f, const std::string& name, const RodStressMap& m) {
  f.group(name);
  f.write_string(name + "/x_name", m.x_name);
  f.write_string(name + "/y_name", m.y_name);
  f.write(name + "/x_edges", m.x_edges);
  f.write(name + "/y_edges", m.y_edges);
  f.write(name + "/all", m.all.data(), m.ny(), m.nx());
  f.write(name + "/high", m.high.data(), m.ny(), m.nx());
}
}  // namespace detail

template <class Sim>
void write_rod_run_file(const std::string& path, const RodMixerConfig& c, const Sim& sim, const RodMixerRunState& st,
                        const RodStressSummary& sum, const std::string& report) {
  h5::File f = h5::File::create(path);
  f.write_string("rod_mixer", "rod_mixer run v1");
  f.write_string("report", report);
  f.write_string("run_key", rod_mixer_run_key(c));
  f.group("/rod_stress");
  const RodStressSampler& s = st.sampler;
  // Single precision: a reference run has 7.5 million rod-samples (the
  // checkpoint keeps them in double, so a resumed run writes these bits).
  const std::vector<double> rows = peak_rows(s.peaks, st.places);
  const std::vector<float> rows_f(rows.begin(), rows.end());
  f.write("/rod_stress/peaks", rows_f.data(), s.peaks.size(), kPeakColumns);
  f.write_string("/rod_stress/peaks_columns", kPeakColumnNames);
  const int ns = s.settings().sections, nphi = s.settings().angles;
  std::vector<double> prof;
  for (int j = 0; j < ns; ++j)
    for (const std::vector<double>* v : {&s.s_over_length_sum, &s.axial_sum_N, &s.shear_sum_N, &s.twist_sum_Nm, &s.bending_sum_Nm})
      prof.push_back(s.mean(*v, std::size_t(j)));
  f.write("/rod_stress/profile", prof.data(), std::size_t(ns), 5);
  f.write_string("/rod_stress/profile_columns", "s_over_L,N_N,abs_V_N,abs_T_Nm,abs_Mb_Nm (means over rod-samples)");
  std::vector<double> map(s.stress_sum_Pa.size());
  for (std::size_t k = 0; k < map.size(); ++k) map[k] = s.mean(s.stress_sum_Pa, k);
  f.write("/rod_stress/mean_stress_Pa", map.data(), std::size_t(ns), std::size_t(nphi));
  f.write_scalar("/rod_stress/weibull_shape", sum.weibull.shape_k);
  f.write_scalar("/rod_stress/weibull_scale_Pa", sum.weibull.scale);
  f.write_scalar("/rod_stress/weibull_threshold_Pa", sum.weibull.threshold);
  f.write_scalar("/rod_stress/weibull_ks_distance", sum.weibull.ks_distance);
  f.write_scalar("/rod_stress/weibull_ks_p_value", sum.weibull.ks_p_value);
  f.write_scalar("/rod_stress/weibull_anderson_darling", sum.weibull.anderson_darling);
  std::vector<double> torque;
  for (std::size_t k = 0; k < st.sample_time_s.size(); ++k) torque.insert(torque.end(), {st.sample_time_s[k], st.sample_torque_Nm[k]});
  f.write("/torque", torque.data(), st.sample_time_s.size(), 2);
  f.write_scalar("/mean_torque_Nm", st.torque_sum_Nm / double(std::max<std::int64_t>(st.measured_steps, 1)));
  f.write_scalar<std::int64_t>("/rods", std::int64_t(sim.particles.size()));
  detail::write_rods_final(f, sim, st);
  const double tail = sum.weibull.threshold;
  const StressPlaces pl = stress_places(s.peaks, st.places, tail, c.geometry, c.diameter_m);
  write_rod_run_summary(f, rod_run_summary(c, sim.particles.size(), st, sum, pl));
  detail::write_stress_map(f, "/rod_stress/vessel_map", vessel_stress_map(s.peaks, st.places, tail, c.geometry, c.diameter_m));
  detail::write_stress_map(f, "/rod_stress/base_map", base_stress_map(s.peaks, st.places, tail, c.geometry, c.diameter_m));
  const std::string xmf = std::filesystem::path(path).replace_extension(".xmf").string();
  detail::write_rods_xdmf(xmf + ".part", std::filesystem::path(path).filename().string(), sim.particles.size(), sim.time_s);
  run_file_detail::commit_with_sidecar(f, xmf);
}

}  // namespace mixstress
