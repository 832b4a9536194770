#pragma once
// The pictures of a finished run, drawn from its HDF5 file: mixer views,
// base-layer map, measurement-cell maps, plots, and a frame sequence.
// Every function writes PNGs via "<name>.part" renamed when complete, and
// throws InputError naming the bad value (snapshot, system, cell, file).
// Views, sequence and standard set: pictures.cpp; plots and cell maps: run_plots.cpp.
#include <cmath>
#include <string>
#include <vector>

#include "mixer_view.hpp"
#include "run_data.hpp"
#include "stress_measure.hpp"

namespace mixstress::render {

struct PictureSettings {
  int width_px = 1600, height_px = 1200;
  Measure measure = Measure::sqrt_j2;
  double range_lo = std::nan(""), range_hi = std::nan("");  // colour range; NaN: 1st-99th percentile
  bool point_gaussian = false;
  bool cull_hidden = true;  // draw only the spheres that may show (same picture, less time)
  bool log_colour = false;  // log10 colour scale; default low end then 1e-3 of the high end if the 1st percentile is <= 0
};

std::vector<double> frame_values(const ParticleFrame& f, Measure m);

void mixer_picture(const RunData& run, std::size_t snapshot, CameraPreset camera, bool cutaway, const PictureSettings& s,
                   const std::string& path);
// The same from in-memory data (a run still in memory: frame_of(Snapshot)).
void mixer_picture(const MixerGeometry& g, const ParticleFrame& f, std::size_t snapshot, CameraPreset camera, bool cutaway,
                   const PictureSettings& s, const std::string& path);
// Particles whose centre lies within thickness_m / 2 of slice_z_m (NaN: the
// lowest layer, centres below one median diameter; thickness NaN: d_med).
void base_map_picture(const RunData& run, std::size_t snapshot, double slice_z_m, double thickness_m, const PictureSettings& s,
                      const std::string& path);
// A system as the picture names call it: "theta25_nd3" (sector, divisions).
std::string system_label(const MeasurementSystem& m);
// system < 0: every system. Returns the files written (tau_D and strain
// maps, cells_tau_D_theta25_nd3.png).
std::vector<std::string> cell_map_pictures(const RunData& run, int system, const PictureSettings& s, const std::string& dir);
void torque_plot(const RunData& run, const PictureSettings& s, const std::string& path);
// cell: the 1-based number shown on the maps.
// The non-empty cell with the highest time-averaged tau_D (1-based number).
int hottest_cell(const SystemResult& m);
void tau_vs_angle_plot(const RunData& run, int system, int cell, const PictureSettings& s, const std::string& path);
// W(I) = W(I=1) I^(phi beta) of every system, I = 1..1000 (log-log).
void w_vs_revolutions_plot(const RunData& run, const PictureSettings& s, const std::string& path);
void w_vs_np_plot_from_run(const RunData& run, const PictureSettings& s, const std::string& path);
void w_vs_np_plot_from_csv(const std::string& csv, const PictureSettings& s, const std::string& path);
// The trade study's table (agitated_bed --study: DIR/study.csv), one point per variant.
void pareto_plot(const std::string& csv, const PictureSettings& s, const std::string& path);
void thread_scaling_plot(const std::string& csv, const PictureSettings& s, const std::string& path);

struct SequenceOptions {
  double every_deg = 0;  // > 0: one revolution of the impeller in steps of this; 0: one frame per snapshot
  CameraPreset camera = CameraPreset::oblique;
  bool cutaway = false;
};
struct SequenceResult {
  std::size_t frames = 0;
  double first_frame_s = 0, mean_frame_s = 0;  // wall time per frame (read, draw, write) after the first
  std::string pattern;                         // e.g. DIR/frame_%04d.png
};
SequenceResult write_sequence(const RunData& run, const SequenceOptions& o, const PictureSettings& s, const std::string& dir);

// The standard set (mixer views, base layer, torque, cell maps, tau_D of the
// headline system's hottest cell, W vs N_p,ave, W vs revolutions). Returns
// the files written.
std::vector<std::string> write_default_pictures(const std::string& run_path, const std::string& dir, const PictureSettings& s = {});
// "<dir of run>/<stem of run>_pictures".
std::string default_picture_dir(const std::string& run_path);
// For the end of a simulation: reports a failure on stderr, true on success;
// throws only Interrupted (render::set_stop_flag).
// files: the pictures written (empty if none).
bool write_default_pictures_or_warn(const std::string& run_path, const std::string& dir, std::vector<std::string>* files = nullptr);

}  // namespace mixstress::render
