#pragma once
// bench_mixer's timed segment: a copy of the stirred state stepped on a
// given thread count, its figures printed, and the medians of repeated runs.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "host/timing.hpp"

namespace mixstress {
namespace bench {

inline double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// One timed segment: `steps` steps on `threads` threads from a copy of the
// stirred state.
struct Segment {
  int threads = 0;
  double seconds = 0, rate = 0;  // wall s; particle-steps/s
  KernelTimers timers;           // s per pass
  double torque_sum = 0;         // N m, the impeller's Tz summed over the steps (the same bits in every run)
  double contacts_per_particle = 0, near_pairs_per_particle = 0, neighbours_per_particle = 0;
  std::int64_t builds = 0, near_builds = 0;
  double near_shell_m = 0;
  double rate_min = 0, rate_max = 0;                    // over the runs a median was taken of
  double largest_overlap_m = 0, smallest_radius_m = 0;  // of any contact at any timed step; of the particles
};

template <class Sim>
Segment time_segment(const Sim& stirred, int threads, std::int64_t steps, int impeller) {
  Sim s = stirred;
  s.reserve_buffers();  // as the run itself has them (a copy has no spare capacity)
  omp_set_num_threads(threads);
  s.timers.reset();
  s.time_phases = true;     // the walls and the integration apart from the gather (no measurable cost)
  s.largest_overlap_m = 0;  // the timed segment's deepest contact
  const std::int64_t builds0 = s.neighbor_list().builds, near_builds0 = s.near_list().builds;
  Segment seg;
  seg.threads = threads;
  double near_sum = 0, contacts_sum = 0;
  const double vessel = s.half_turn_periodic() ? 2 : 1;  // the vessel's share simulated, inverted
  const double t0 = now_s();
  for (std::int64_t k = 0; k < steps; ++k) {
    s.step({.read_particles = k + 1 == steps});  // only the impeller load and counts are read in between
    seg.torque_sum += double(s.body_load(impeller).torque.z);
    contacts_sum += (double(s.vessel_pair_contacts()) + vessel * double(s.wall_contacts())) / vessel;  // (a half's seam pairs once)
    near_sum += double(s.near_list().size());
  }
  seg.seconds = now_s() - t0;
  const double n = double(s.particles.size());
  seg.rate = n * double(steps) / seg.seconds;
  seg.timers = s.timers;
  seg.contacts_per_particle = contacts_sum / double(steps) / n;
  seg.near_pairs_per_particle = near_sum / double(steps) / n;
  seg.neighbours_per_particle = double(s.neighbor_list().pair_count()) / n;
  seg.builds = s.neighbor_list().builds - builds0;
  seg.near_builds = s.near_list().builds - near_builds0;
  seg.near_shell_m = double(s.near_shell());
  seg.largest_overlap_m = s.largest_overlap_m;
  seg.smallest_radius_m = s.smallest_radius_m();
  return seg;
}

// `base_rate`: a 1-thread rate to compare with (0: none).
inline void print_segment(const Segment& g, double base_rate, std::int64_t steps) {
  std::printf("threads %d: %lld steps in %.3f s, %.4g particle-steps/s, %.2f us/step", g.threads, static_cast<long long>(steps), g.seconds,
              g.rate, g.seconds / double(steps) * 1e6);
  if (base_rate > 0) std::printf(", speed-up %.2f, efficiency %.2f\n", g.rate / base_rate, g.rate / base_rate / g.threads);
  else std::printf(" (no 1-thread run to compare)\n");
  const auto row = [&](const char* name, double s) {
    std::printf("  %-26s %8.2f us/step  %5.1f %%\n", name, s / double(steps) * 1e6, 100 * s / g.seconds);
  };
  for (int k = 0; k < static_cast<int>(Kernel::count); ++k) {
    row(std::string(kKernelNames[k]).c_str(), g.timers.seconds[k]);
    if (k != static_cast<int>(Kernel::finish) || !g.timers.phases_timed()) continue;
    // The finish pass's parts: each thread's busy time, averaged; the rest
    // of the master's time is waiting, the join, the load sums and the
    // threads' imbalance.
    double busy = 0;
    for (int f = 0; f < static_cast<int>(FinishPhase::count); ++f) {
      row(("  " + std::string(kFinishPhaseNames[f])).c_str(), g.timers.finish_phase_s[f]);
      busy += g.timers.finish_phase_s[f];
    }
    row("  rest (waits, join, sums)", g.timers.seconds[k] - busy);
  }
  const double timed = g.timers.total();
  row("other", g.seconds - timed);
  std::printf(
      "  mean impeller torque Tz = %.4f N m, contacts/particle %.3f (particle and wall), neighbour builds %lld, "
      "neighbours/particle %.2f (half list)\n",
      g.torque_sum / double(steps), g.contacts_per_particle, static_cast<long long>(g.builds), g.neighbours_per_particle);
  std::printf("  near list (shell %.3g mm): builds %lld, pairs/particle %.3f\n", g.near_shell_m * 1e3,
              static_cast<long long>(g.near_builds), g.near_pairs_per_particle);
  std::printf("  largest overlap at any timed step: %.4g mm, %.4f of the smallest radius (particle-particle and wall)\n",
              g.largest_overlap_m * 1e3, g.largest_overlap_m / g.smallest_radius_m);
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// The median rate (and the range), and each pass's median time (the counts
// and the torque are the same in every run).
inline Segment median_segment(const std::vector<Segment>& runs) {
  Segment m = runs.front();
  std::vector<double> x;
  for (const Segment& s : runs) x.push_back(s.rate);
  m.rate = median(x);
  m.rate_min = *std::min_element(x.begin(), x.end());
  m.rate_max = *std::max_element(x.begin(), x.end());
  m.seconds = m.rate > 0 ? runs.front().rate * runs.front().seconds / m.rate : 0;
  // Each timer's median: the passes', then the finish pass's parts.
  const auto medians = [&](auto member) {
    auto& out = m.timers.*member;
    for (std::size_t k = 0; k < out.size(); ++k) {
      x.clear();
      for (const Segment& s : runs) x.push_back((s.timers.*member)[k]);
      out[k] = median(x);
    }
  };
  medians(&KernelTimers::seconds);
  medians(&KernelTimers::finish_phase_s);
  return m;
}

}  // namespace bench
}  // namespace mixstress
