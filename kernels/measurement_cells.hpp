#pragma once
// Measurement cells of a lab-frame sector (../shared/spec/hare-bed.md section
// 4): which cell holds a particle centre, and the per-cell sums of one sampling
// instant (contact stress sums of every estimator, particle count, mass,
// mass x tangential velocity) for many measurement systems in one pass over the particles.
// Sums are taken per block of particles and the blocks added in order, so the
// result does not depend on the thread count.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "reductions.hpp"
#include "stress_estimators.hpp"
#include "vec3.hpp"

namespace mixstress {

// One measurement system's cells: a sector of angle sector_rad centred on the
// lab angle centre_rad, radius 0..R cut into n equal-volume annuli
// (r_i = R sqrt(i/n)) and height 0..H into n equal layers. Cell index
// k = layer * n + annulus (0-based; users see k + 1: inner-bottom first,
// outward along the radius, then row by row upward).
struct SectorCells {
  double centre_cos = 1, centre_sin = 0;  // of the sector's centre angle
  double tan_half = 0;                    // tan(sector / 2); sector < 180 deg
  double radius_m = 0, height_m = 0;
  int divisions = 0;

  static SectorCells make(double sector_rad, double centre_rad, int divisions, double radius_m, double height_m) {
    return {std::cos(centre_rad), std::sin(centre_rad), std::tan(0.5 * sector_rad), radius_m, height_m, divisions};
  }
  int cells() const { return divisions * divisions; }
  // Cell edges (half-open [lower, upper), except that r = R and z = H belong to
  // the outer and top cells): angle in [-sector/2, +sector/2) about the centre;
  // a centre on the axis (r = 0) belongs to every sector's inner column.
  MIXSTRESS_INLINE int cell_of(double x, double y, double z) const {
    if (!(z >= 0 && z <= height_m)) return -1;
    const double along = centre_cos * x + centre_sin * y, across = -centre_sin * x + centre_cos * y;
    const double r2 = x * x + y * y;
    if (r2 > radius_m * radius_m) return -1;
    if (r2 > 0 && !(along > 0 && across >= -tan_half * along && across < tan_half * along)) return -1;
    const int annulus = std::min(divisions - 1, static_cast<int>(divisions * r2 / (radius_m * radius_m)));
    const int layer = std::min(divisions - 1, static_cast<int>(divisions * z / height_m));
    return layer * divisions + annulus;
  }
};

// Sums of one cell at one instant (or over many instants).
struct CellSums {
  double stress_Nm[9] = {};  // sum over particles in the cell of sum_contacts f_i l_j (lab x, y, z)
  double count = 0, mass_kg = 0;
  double mass_v_theta = 0;          // kg m/s: sum m v_theta
  double mass_r = 0, mass_z = 0;    // kg m: where the cell's mass sits (abscissae of the strain-rate stencil)
  double normal_stress_Nm[9] = {};  // the same sum of the normal forces only, f_n (x) l
  double face_stress_Nm[3] = {};    // the per-face sums (rr, theta theta, zz; kernels/stress_estimators.hpp)
  static constexpr int kValues = 26;
  CellSums& operator+=(const CellSums& o) {
    for (int k = 0; k < 9; ++k) stress_Nm[k] += o.stress_Nm[k];
    count += o.count;
    mass_kg += o.mass_kg;
    mass_v_theta += o.mass_v_theta;
    mass_r += o.mass_r;
    mass_z += o.mass_z;
    for (int k = 0; k < 9; ++k) normal_stress_Nm[k] += o.normal_stress_Nm[k];
    for (int k = 0; k < 3; ++k) face_stress_Nm[k] += o.face_stress_Nm[k];
    return *this;
  }
  // Every value in one order (checkpoints): the writer and the reader walk it.
  template <class F>
  void for_each_value(F&& f) {
    for (double& x : stress_Nm) f(x);
    for (double* x : {&count, &mass_kg, &mass_v_theta, &mass_r, &mass_z}) f(*x);
    for (double& x : normal_stress_Nm) f(x);
    for (double& x : face_stress_Nm) f(x);
  }
};

// The particles of one sampling instant, as the cells read them.
// alternatives may be null (then the other estimators' sums stay 0).
template <class T>
struct CellInputs {
  std::int64_t n = 0;
  const Vec3<T>* position = nullptr;
  const Vec3<T>* velocity = nullptr;
  const T* inv_mass = nullptr;
  const Mat3<T>* contact_stress = nullptr;
  const StressAlternatives<T>* alternatives = nullptr;
};

// Block b's (kReductionBlock particles) per-cell sums for every system (cells
// of system s start at offset[s]) of one instant, added to acc (the block's
// cells). A driver (host/openmp/cell_sums.hpp) runs the blocks and adds
// them in order (add_cell_blocks).
template <class T>
MIXSTRESS_INLINE void sum_cell_block(std::span<const SectorCells> systems, std::span<const int> offset, const CellInputs<T>& in,
                                     std::int64_t b, CellSums* acc) {
  const std::int64_t end = std::min(in.n, (b + 1) * kReductionBlock);
  for (std::int64_t i = b * kReductionBlock; i < end; ++i) {
    const double x = in.position[i].x, y = in.position[i].y, z = in.position[i].z;
    const double r2 = x * x + y * y;
    const double m = 1.0 / double(in.inv_mass[i]);
    const double r = std::sqrt(r2);
    const double v_theta = r2 > 0 ? (x * double(in.velocity[i].y) - y * double(in.velocity[i].x)) / r : 0.0;
    for (std::size_t s = 0; s < systems.size(); ++s) {
      const int k = systems[s].cell_of(x, y, z);
      if (k < 0) continue;
      CellSums& c = acc[offset[s] + k];
      for (int e = 0; e < 9; ++e) c.stress_Nm[e] += double(in.contact_stress[i].m[e]);
      c.count += 1;
      c.mass_kg += m;
      c.mass_v_theta += m * v_theta;
      c.mass_r += m * r;
      c.mass_z += m * z;
      if (!in.alternatives) continue;
      const StressAlternatives<T>& a = in.alternatives[i];
      for (int e = 0; e < 9; ++e) c.normal_stress_Nm[e] += double(a.normal.m[e]);
      for (int e = 0; e < 3; ++e) c.face_stress_Nm[e] += double(a.face[e]);
    }
  }
}

// The blocks' sums (`blocks` runs of out.size() cells) added in block order.
inline void add_cell_blocks(const std::vector<CellSums>& block_sums, std::int64_t blocks, std::span<CellSums> out) {
  const std::size_t cells = out.size();
  for (std::size_t k = 0; k < cells; ++k) out[k] = CellSums{};
  for (std::int64_t b = 0; b < blocks; ++b)
    for (std::size_t k = 0; k < cells; ++k) out[k] += block_sums[std::size_t(b) * cells + k];
}

}  // namespace mixstress
