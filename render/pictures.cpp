// The particle views of a run (mixer views, base layer, the frame
// sequence) and the standard set; its plots and cell maps: run_plots.cpp.
#include "host/errors.hpp"
#include "pictures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "style.hpp"

namespace mixstress::render {

namespace fs = std::filesystem;

std::vector<double> frame_values(const ParticleFrame& f, Measure m) {
  std::vector<double> v(f.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = particle_measure(m, &f.stress_Nm[9 * i], f.radius_m[i], &f.velocity_m_s[3 * i]);
  return v;
}

namespace {

double wrap_deg(double rad) {
  double d = std::fmod(rad * 180 / M_PI, 360.0);
  return d < 0 ? d + 360 : d;
}

std::string frame_title(const ParticleFrame& f, std::size_t k, const std::string& extra = "") {
  return fmt::format("t = {:.4f} s, revolution {:.3f}, impeller (blade 1) at {:.1f} deg, snapshot {}{}", f.time_s, f.revolution,
                     wrap_deg(f.impeller_angle_rad), k, extra);
}

std::pair<double, double> colour_range(const PictureSettings& s, const std::vector<double>& v) {
  if (std::isfinite(s.range_lo) && std::isfinite(s.range_hi)) return {s.range_lo, s.range_hi};
  auto r = robust_range(v);
  if (std::isfinite(s.range_lo)) r.first = s.range_lo;
  if (std::isfinite(s.range_hi)) r.second = s.range_hi;
  if (s.log_colour && !std::isfinite(s.range_lo) && !(r.first > 0)) r.first = 1e-3 * r.second;
  if (!(r.second > r.first)) throw InputError(fmt::format("colour range [{}, {}] is empty", r.first, r.second));
  return r;
}

MixerViewOptions view_options(const PictureSettings& s, CameraPreset c, bool cutaway, bool base_map,
                              const std::pair<double, double>& range) {
  MixerViewOptions o;
  o.width_px = s.width_px;
  o.height_px = s.height_px;
  o.camera = c;
  o.cutaway = cutaway;
  o.base_map = base_map;
  o.point_gaussian = s.point_gaussian;
  o.scalar_title = measure_label(s.measure);
  o.label_format = s.log_colour ? "%.2g" : auto_label_format(range.first, range.second);
  o.log_colour = s.log_colour;
  o.cull_hidden = s.cull_hidden;
  return o;
}

}  // namespace

void mixer_picture(const RunData& run, std::size_t snapshot, CameraPreset camera, bool cutaway, const PictureSettings& s,
                   const std::string& path) {
  mixer_picture(run.geometry(), run.snapshot(snapshot), snapshot, camera, cutaway, s, path);
}

void mixer_picture(const MixerGeometry& g, const ParticleFrame& f, std::size_t snapshot, CameraPreset camera, bool cutaway,
                   const PictureSettings& s, const std::string& path) {
  const std::vector<double> v = frame_values(f, s.measure);
  const auto range = colour_range(s, v);
  MixerView view(g, view_options(s, camera, cutaway, false, range));
  view.set_particles(f.position_m, f.radius_m, v);
  view.set_range(range.first, range.second);
  view.set_impeller_angle_rad(f.impeller_angle_rad);
  view.set_title(frame_title(f, snapshot, cutaway ? " (front half cut away)" : ""));
  view.write_png(path);
}

void base_map_picture(const RunData& run, std::size_t snapshot, double slice_z_m, double thickness_m, const PictureSettings& s,
                      const std::string& path) {
  const ParticleFrame f = run.snapshot(snapshot);
  const double d = run.config().sizes.median_diameter_m;
  double z0 = 0, z1 = d;  // lowest layer: centres below one median diameter
  if (std::isfinite(slice_z_m) || std::isfinite(thickness_m)) {
    const double t = std::isfinite(thickness_m) ? thickness_m : d;
    const double zc = std::isfinite(slice_z_m) ? slice_z_m : 0.5 * d;
    if (!(t > 0)) throw InputError(fmt::format("slice thickness {} m must be positive", t));
    z0 = zc - 0.5 * t;
    z1 = zc + 0.5 * t;
  }
  const std::vector<double> all = frame_values(f, s.measure);
  std::vector<double> pos, rad, val;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double z = f.position_m[3 * i + 2];
    if (z < z0 || z > z1) continue;
    pos.insert(pos.end(), {f.position_m[3 * i], f.position_m[3 * i + 1], z});
    rad.push_back(f.radius_m[i]);
    val.push_back(all[i]);
  }
  if (val.empty())
    throw InputError(fmt::format("no particle centre in the slice z = {:.4g} .. {:.4g} mm of snapshot {}", z0 * 1e3, z1 * 1e3, snapshot));
  const auto range = colour_range(s, val);
  MixerView view(run.geometry(), view_options(s, CameraPreset::top, false, true, range));
  view.set_particles(pos, rad, val);
  view.set_range(range.first, range.second);
  view.set_impeller_angle_rad(f.impeller_angle_rad);
  view.set_title(frame_title(f, snapshot) +
                 fmt::format("\nbase layer: {} particles with centres at z = {:.3g} .. {:.3g} mm, seen from above; "
                             "the impeller turns anticlockwise",
                             val.size(), z0 * 1e3, z1 * 1e3));
  view.write_png(path);
}

SequenceResult write_sequence(const RunData& run, const SequenceOptions& o, const PictureSettings& s, const std::string& dir) {
  const std::size_t n_snap = run.snapshot_count();
  if (n_snap == 0) throw InputError(run.path() + " has no snapshots to make a sequence of");
  if (o.every_deg < 0 || o.every_deg > 360) throw InputError(fmt::format("sequence step {} deg out of range (0, 360]", o.every_deg));
  // Frame plan: (snapshot, impeller angle). Rotating mode: one revolution in
  // steps of every_deg from the first snapshot of the last revolution; each
  // frame shows the particles of the snapshot nearest in revolution.
  std::vector<std::pair<std::size_t, double>> plan;
  std::vector<double> revs(n_snap);
  for (std::size_t k = 0; k < n_snap; ++k) revs[k] = run.snapshot_revolution(k);
  if (o.every_deg == 0) {
    for (std::size_t k = 0; k < n_snap; ++k) plan.emplace_back(k, std::nan(""));
  } else {
    std::size_t k0 = 0;
    while (k0 + 1 < n_snap && revs[k0] <= revs.back() - 1 + 1e-9) ++k0;
    const double a0 = run.snapshot_angle_rad(k0);
    const int frames = std::max(1, int(std::lround(360.0 / o.every_deg)));
    for (int j = 0; j < frames; ++j) {
      const double rev = revs[k0] + j * o.every_deg / 360;
      std::size_t best = k0;
      for (std::size_t k = k0; k < n_snap; ++k)
        if (std::abs(revs[k] - rev) < std::abs(revs[best] - rev)) best = k;
      plan.emplace_back(best, a0 + j * o.every_deg * M_PI / 180);
    }
  }
  // One colour range for the whole movie.
  std::vector<double> pool;
  std::size_t loaded = SIZE_MAX;
  ParticleFrame f;
  for (std::size_t k = 0; k < n_snap; ++k) {
    const auto v = frame_values(run.snapshot(k), s.measure);
    pool.insert(pool.end(), v.begin(), v.end());
  }
  const auto range = colour_range(s, pool);
  pool.clear();
  pool.shrink_to_fit();
  fs::create_directories(dir);
  MixerView view(run.geometry(), view_options(s, o.camera, o.cutaway, false, range));
  view.set_range(range.first, range.second);
  SequenceResult res;
  res.pattern = (fs::path(dir) / "frame_%04d.png").string();
  double rest_s = 0;
  for (std::size_t j = 0; j < plan.size(); ++j) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto [k, angle] = plan[j];
    if (k != loaded) {
      f = run.snapshot(k);
      view.set_particles(f.position_m, f.radius_m, frame_values(f, s.measure));
      loaded = k;
    }
    const double a = std::isnan(angle) ? f.impeller_angle_rad : angle;
    view.set_impeller_angle_rad(a);
    view.set_title(std::isnan(angle)
                       ? frame_title(f, k)
                       : fmt::format("impeller (blade 1) at {:.1f} deg; particles of snapshot {} (t = {:.4f} s, revolution {:.3f}, "
                                     "impeller at {:.1f} deg)",
                                     wrap_deg(a), k, f.time_s, f.revolution, wrap_deg(f.impeller_angle_rad)));
    view.write_png((fs::path(dir) / fmt::format("frame_{:04d}.png", j)).string());
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (j == 0) res.first_frame_s = dt;
    else rest_s += dt;
  }
  res.frames = plan.size();
  res.mean_frame_s = plan.size() > 1 ? rest_s / double(plan.size() - 1) : res.first_frame_s;
  return res;
}

std::vector<std::string> write_default_pictures(const std::string& run_path, const std::string& dir, const PictureSettings& s) {
  const RunData run(run_path);
  fs::create_directories(dir);
  std::vector<std::string> out;
  auto at = [&](const std::string& name) {
    out.push_back((fs::path(dir) / name).string());
    return out.back();
  };
  if (run.snapshot_count() > 0) {
    const std::size_t last = run.snapshot_count() - 1;
    mixer_picture(run, last, CameraPreset::oblique, false, s, at("mixer_oblique.png"));
    mixer_picture(run, last, CameraPreset::oblique, true, s, at("mixer_oblique_cutaway.png"));
    mixer_picture(run, last, CameraPreset::top, false, s, at("mixer_top.png"));
    mixer_picture(run, last, CameraPreset::side, true, s, at("mixer_side_cutaway.png"));
    base_map_picture(run, last, std::nan(""), std::nan(""), s, at("base_layer.png"));
  }
  torque_plot(run, s, at("torque.png"));
  const auto ms = run.measurement();
  if (!ms.empty()) {
    for (auto& p : cell_map_pictures(run, -1, s, dir)) out.push_back(p);
    const std::size_t head = headline_system(ms);
    const int hot = hottest_cell(ms[head]);
    tau_vs_angle_plot(run, int(head), hot, s, at(fmt::format("tau_D_vs_angle_{}_cell_{}.png", system_label(ms[head].system), hot)));
    if (ms.size() > 1) w_vs_np_plot_from_run(run, s, at("W_vs_Np.png"));
    w_vs_revolutions_plot(run, s, at("W_vs_revolutions.png"));
  }
  return out;
}

std::string default_picture_dir(const std::string& run_path) {
  const fs::path p(run_path);
  return (p.parent_path() / (p.stem().string() + "_pictures")).string();
}

bool write_default_pictures_or_warn(const std::string& run_path, const std::string& dir, std::vector<std::string>* written) {
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const auto files = write_default_pictures(run_path, dir);
    if (written) *written = files;
    std::fprintf(stderr, "pictures: %zu PNG files in %s (%.1f s)\n", files.size(), dir.c_str(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return true;
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pictures not written (%s); redraw them with render_run %s\n", e.what(), run_path.c_str());
    return false;
  }
}

}  // namespace mixstress::render
