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

struct KernelTimers {
  std::array<double, static_cast<int>(Kernel::count)> seconds{};
  void reset() { seconds.fill(0); }
  double total() const {
    double s = 0;
    for (double x : seconds) s += x;
    return s;
  }
};

class ScopedTimer {
 public:
  ScopedTimer(KernelTimers& t, Kernel k) : t_(t), k_(k), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    t_.seconds[static_cast<int>(k_)] += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
 private:
  KernelTimers& t_;
  Kernel k_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace mixstress
