#pragma once
// The rods' internal loads and surface stresses sampled over a run
// (../shared/spec/rod-stresses.md): at each sampled step, from the point
// loads of its force evaluation (host/rod_point_loads.hpp), every rod's
// profile (kernels/rod_internal_loads.hpp) at n_s sections and n_phi
// angles; summed into profiles averaged over rods and samples, and each
// rod-sample's largest maximum absolute principal stress kept with where it
// is on the rod (s, phi) and in the scene (its centre and axis). The rods'
// profiles are computed in parallel, each alone, and summed in slot order:
// the same bits on any thread count.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "../kernels/particle_store.hpp"
#include "../kernels/rigid_rotation.hpp"
#include "../kernels/rod_internal_loads.hpp"
#include "errors.hpp"
#include "rod_point_loads.hpp"

namespace mixstress {

struct RodStressSettings {
  int sections = 21;  // n_s over the cylindrical part, odd (the centre-plane among them)
  int angles = 16;    // n_phi around the circumference

  void check() const {
    if (sections < 1 || sections % 2 == 0 || sections > 1001)
      throw InputError(fmt::format("rod stress sections = {}: must be odd (the centre-plane is a section) and in [1, 1001]", sections));
    if (angles < 1 || angles > 3600) throw InputError(fmt::format("rod stress angles = {}: must be in [1, 3600]", angles));
  }
};

// One rod at one sample: its largest maximum absolute principal stress.
struct RodStressPeak {
  std::int32_t rod_id;
  double time_s;
  double stress_Pa;
  double s_over_length;     // section of the peak, s / L (L = 2 (a + r), the rod's full length)
  double phi_rad;           // angle of the peak from section_reference (0: facing up)
  int section;              // index, 0 .. n_s - 1
  double centre_stress_Pa;  // the largest over phi at the centre-plane section
  Vec3<double> position_m, axis;
};

class RodStressSampler {
 public:
  explicit RodStressSampler(RodStressSettings s = {}) : settings_(s) {
    settings_.check();
    const std::size_t ns = std::size_t(s.sections);
    axial_sum_N.assign(ns, 0);
    shear_sum_N.assign(ns, 0);
    twist_sum_Nm.assign(ns, 0);
    s_over_length_sum.assign(ns, 0);
    bending_sum_Nm.assign(ns, 0);
    stress_sum_Pa.assign(ns * std::size_t(s.angles), 0);
    rod_profile_angles(s.angles, cos_sin_);
  }
  const RodStressSettings& settings() const { return settings_; }

  // Every rod of `p` (the slots of `loads`) at simulated time t.
  template <class T>
  void sample(const ParticleStore<T>& p, const RodPointLoads<T>& loads, Vec3<T> gravity_m_s2, double time_s) {
    const std::int64_t n = std::int64_t(p.size());
    const int ns = settings_.sections, nphi = settings_.angles;
    const std::int64_t width = 4 * ns + std::int64_t(ns) * nphi;
    scratch_.resize(std::size_t(n * width));
    peaks_now_.resize(std::size_t(n));
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      double* row = scratch_.data() + i * width;
      const RodBody<double> b{
          cast<double>(body_axis(p.orientation[i])), double(p.half_length[i]),  double(p.radius[i]), 1 / double(p.inv_mass[i]),
          cast<double>(p.angular_velocity[i]),       cast<double>(gravity_m_s2)};
      converted_loads(loads, i, thread_loads());
      const std::vector<RodPointLoad<double>>& l = thread_loads();
      peaks_now_[std::size_t(i)] = rod_stress_profile(b, l.data(), std::int64_t(l.size()), ns, nphi, cos_sin_.data(),
                                                      RodProfileOut<double>{row, row + ns, row + 2 * ns, row + 3 * ns, row + 4 * ns});
    }
    for (std::int64_t i = 0; i < n; ++i) {
      const double* row = scratch_.data() + i * width;
      const double a = double(p.half_length[i]), length = 2 * (a + double(p.radius[i]));
      for (int j = 0; j < ns; ++j) {
        s_over_length_sum[j] += rod_section_position(a, j, ns) / length;
        axial_sum_N[j] += row[j];
        shear_sum_N[j] += row[ns + j];
        twist_sum_Nm[j] += std::abs(row[2 * ns + j]);
        bending_sum_Nm[j] += row[3 * ns + j];
      }
      for (std::int64_t k = 0; k < std::int64_t(ns) * nphi; ++k) stress_sum_Pa[k] += row[4 * ns + k];
      const RodProfilePeak<double> pk = peaks_now_[std::size_t(i)];
      const double* centre = row + 4 * ns + std::int64_t(ns / 2) * nphi;
      peaks.push_back({p.id[i], time_s, pk.stress_Pa, rod_section_position(a, pk.section, ns) / length, 2 * M_PI * pk.phi / nphi,
                       pk.section, *std::max_element(centre, centre + nphi), cast<double>(p.position[i]),
                       cast<double>(body_axis(p.orientation[i]))});
    }
    rod_samples += n;
    ++samples;
  }

  // Means over rod-samples (N signed, the others magnitudes).
  double mean(const std::vector<double>& sum, std::size_t k) const { return rod_samples > 0 ? sum[k] / double(rod_samples) : 0; }

  std::vector<double> axial_sum_N, shear_sum_N, twist_sum_Nm, bending_sum_Nm;  // per section: N, |V|, |T|, |M_b|
  std::vector<double> s_over_length_sum;                                       // per section: its s / L
  std::vector<double> stress_sum_Pa;                                           // per section x angle
  std::vector<RodStressPeak> peaks;                                            // per rod and sample, in sample then slot order
  std::int64_t rod_samples = 0, samples = 0;

 private:
  template <class T>
  static void converted_loads(const RodPointLoads<T>& loads, std::int64_t i, std::vector<RodPointLoad<double>>& out) {
    out.clear();
    const RodPointLoad<T>* l = loads.of(i);
    for (std::int64_t k = 0; k < loads.count(i); ++k)
      out.push_back({cast<double>(l[k].force_N), cast<double>(l[k].arm_m), cast<double>(l[k].couple_Nm)});
  }
  static std::vector<RodPointLoad<double>>& thread_loads() {
    thread_local std::vector<RodPointLoad<double>> v;
    return v;
  }

  RodStressSettings settings_;
  std::vector<double> scratch_;
  std::vector<RodProfilePeak<double>> peaks_now_;
  std::vector<double> cos_sin_;
};

}  // namespace mixstress
