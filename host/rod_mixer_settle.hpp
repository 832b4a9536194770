#pragma once
// Settling the rod mixer's bed with the impeller at rest, into the cache of
// the settled bed (keyed by every input that shapes it), with checkpoints:
// a settling stopped by a signal, the end of a session or a crash goes on
// from its last checkpoint when the same command runs again, to the same
// bits as one that was never stopped. The checkpoint sits beside the cache
// (<settled stem>.settling.h5), keyed by the same inputs, and is written at
// a check of the kinetic energy (every 2,000 steps), so the checks fall on
// the same steps after a resume; it is removed once the bed is settled.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "rod_box.hpp"
#include "rod_mixer.hpp"
#include "state_file.hpp"

namespace mixstress {

inline constexpr std::int64_t kRodSettleCheckSteps = 2000;

// <settled stem>.settling.h5: the settling's checkpoint.
inline std::string rod_settling_path(const std::string& settled_path) {
  return std::filesystem::path(settled_path).replace_extension(".settling.h5").string();
}

// The settling checkpoint's key: the settled bed's inputs.
inline std::string rod_mixer_settling_key(const RodMixerConfig& c) { return "rod_mixer settling v1 " + rod_mixer_bed_inputs(c); }

struct RodSettleControl {
  std::string settled_path;                // the cache of the settled bed
  double checkpoint_minutes = 30;          // wall time between checkpoints
  std::int64_t stop_after_steps = -1;      // >= 0: checkpoint and stop at the first check past this step (tests)
  const std::atomic<int>* stop = nullptr;  // set by a signal: checkpoint and stop
};

// The settled bed into sim (built, without state): loaded from the cache if
// it holds these inputs, else settled (from the checkpoint if one holds
// them) and saved. False if stopped (the checkpoint then holds the
// settling). Progress on stderr, what was done on stdout.
template <class Sim>
bool settle_rod_mixer(Sim& sim, const RodMixerConfig& c, const RodSettleControl& ctl) {
  const std::string key = rod_mixer_settled_key(c), part_key = rod_mixer_settling_key(c);
  const std::string part = rod_settling_path(ctl.settled_path);
  if (state_key(ctl.settled_path) == key) {
    load_state(sim, ctl.settled_path, key);
    std::printf("settled bed loaded from %s (t = %.4f s)\n", ctl.settled_path.c_str(), sim.time_s);
    return true;
  }
  double fill_top_m = 0;  // the fill's highest rod centre: when the bed has landed
  if (state_key(part) == part_key) {
    load_state(sim, part, part_key, [&](const h5::File& f) { fill_top_m = f.read_scalar<double>("settle/fill_top_m"); });
    std::printf("settling resumed from %s (t = %.4f s)\n", part.c_str(), sim.time_s);
  } else {
    sim.prepare();
    for (const Vec3<double>& x : sim.particles.position) fill_top_m = std::max(fill_top_m, x.z);
  }
  const auto save_part = [&] {
    save_state(sim, part, part_key, [&](h5::File& f) {
      f.group("settle");
      f.write_scalar("settle/fill_top_m", fill_top_m);
    });
  };
  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  auto last_save = wall0;
  std::atomic<int> stop{0};
  const RodSettleReport st = settle_rod_box<Sim>(
      sim, fill_top_m, c.ke_per_rod_J, c.settle_max_s, kRodSettleCheckSteps,
      [&](const Sim& s, double ke, double rate) {
        std::fprintf(stderr,
                     isatty(STDERR_FILENO) ? "\rsettle: t = %.4f s, KE/rod = %.3g J, %.0f steps/s   "
                                           : "settle: t = %.4f s, KE/rod = %.3g J, %.0f steps/s\n",
                     s.time_s, ke, rate);
        if ((ctl.stop && ctl.stop->load() != 0) || (ctl.stop_after_steps >= 0 && s.step_count >= ctl.stop_after_steps)) {
          stop.store(1);
        } else if (std::chrono::duration<double>(clock::now() - last_save).count() > 60 * ctl.checkpoint_minutes) {
          save_part();
          last_save = clock::now();
        }
      },
      &stop);
  std::fprintf(stderr, "\n");
  if (st.interrupted) {
    save_part();
    std::fprintf(stderr, "rod_mixer: interrupted while settling (t = %.4f s): checkpoint written to %s; the same command goes on from it\n",
                 st.time_s, part.c_str());
    return false;
  }
  std::printf("settled: %.4f s simulated (%s), KE/rod %.3g J, %.1f s wall\n", st.time_s, st.converged ? "below the threshold" : "time cap",
              st.ke_per_rod_J, std::chrono::duration<double>(clock::now() - wall0).count());
  save_state(sim, ctl.settled_path, key);
  std::printf("settled bed saved to %s\n", ctl.settled_path.c_str());
  std::remove(part.c_str());
  return true;
}

}  // namespace mixstress
