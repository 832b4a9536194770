#pragma once
// Wall-clock time per kernel, accumulated over a run.
#include <array>
#include <chrono>
#include <string_view>

namespace mixstress {

// The step's passes: kick + drift (+ checks), a pass of its own only after
// a step that did not run it (Simulation::step); pair forces; gather + walls
// + closing kick (+ the next step's kick + drift when fused; one pass); and,
// at rebuilds, sort and neighbour list.
enum class Kernel { sort, neighbor, pair_forces, finish, kick_drift, count };

inline constexpr std::array<std::string_view, 5> kKernelNames{"sort", "neighbour list", "pair forces", "gather+walls+kick+drift",
                                                              "separate drift"};

// The finish pass's phases, timed block by block when asked
// (Simulation::time_phases): each thread's busy time in them, averaged over
// the team. What the master's finish timer holds beyond their sum is its
// waiting (for the pair pass near a boundary between threads, at the
// join), the wall loads' sums and the threads' imbalance.
enum class FinishPhase { gather, walls, integrate, count };
inline constexpr std::array<std::string_view, 3> kFinishPhaseNames{"gather", "walls", "kick+drift"};

struct KernelTimers {
  std::array<double, static_cast<int>(Kernel::count)> seconds{};
  std::array<double, static_cast<int>(FinishPhase::count)> finish_phase_s{};  // parts of seconds[finish]
  void reset() {
    seconds.fill(0);
    finish_phase_s.fill(0);
  }
  bool phases_timed() const { return finish_phase_s[0] + finish_phase_s[1] + finish_phase_s[2] > 0; }
  double total() const {
    double s = 0;
    for (double x : seconds) s += x;
    return s;
  }
};

class ScopedTimer {
 public:
  ScopedTimer(KernelTimers& t, Kernel k) : t_(t), k_(k), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() { t_.seconds[static_cast<int>(k_)] += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  KernelTimers& t_;
  Kernel k_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace mixstress
