// stability_map: the largest stable dt / t_c of the sphere engine at the
// extremes of the contact law (host/stability_probe.hpp): restitution 0.1,
// 0.42, 0.99 at stiffness x1 and x100, friction 0 and 1, rolling friction
// 0 and 0.5, single precision; each by bisection on dt / t_c between a
// stable and an unstable value, --steps steps per trial. Prints a Markdown
// table (docs/stability.md).
#include <omp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "host/command_line.hpp"
#include "host/stability_probe.hpp"

using namespace mixstress;

namespace {

struct Row {
  std::string name;
  StabilityCase c;
  bool single = false;
};

template <class T>
double largest_stable(const StabilityCase& c, std::int64_t steps, double tolerance, int& trials) {
  double lo = 0.05, hi = 1.6;  // stable at lo is checked; hi is past any explicit scheme's limit here
  if (!probe_stability<T>(c, lo, steps).stable) return 0;
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    ++trials;
    (probe_stability<T>(c, mid, steps).stable ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stability_map: the largest stable dt / t_c at the extremes of the contact law (a pile of ~100 spheres)"};
  std::int64_t steps = 100000;
  double tolerance = 0.01;
  int threads = 1;
  add_number(app, "--steps", steps, "steps per trial", NumberRule{100, 1e9, true, false, ""})->capture_default_str();
  add_number(app, "--tolerance", tolerance, "bisection stops at this width of dt / t_c [-]", NumberRule{1e-4, 0.5, false, false, ""})
      ->capture_default_str();
  add_number(app, "--threads", threads, "threads", NumberRule{1, 256, true, false, ""})->capture_default_str();
  if (const int rc = parse_command_line(app, argc, argv); rc >= 0) return rc;
  omp_set_num_threads(threads);
  const StabilityCase ref;  // e 0.42, x1, mu 0.5, mu_r 0.1
  std::vector<Row> rows;
  for (double e : {0.1, 0.42, 0.99})
    for (double k : {1.0, 100.0}) {
      StabilityCase c = ref;
      c.restitution = e, c.stiffness_scale = k;
      rows.push_back({fmt::format("restitution {}, stiffness x{}", e, k), c});
    }
  for (double mu : {0.0, 1.0}) {
    StabilityCase c = ref;
    c.friction = mu;
    rows.push_back({fmt::format("sliding friction {} (restitution 0.42)", mu), c});
  }
  for (double mr : {0.0, 0.5}) {
    StabilityCase c = ref;
    c.rolling_friction = mr;
    rows.push_back({fmt::format("rolling friction {} (restitution 0.42)", mr), c});
  }
  rows.push_back({"single precision (restitution 0.42)", ref, true});
  std::printf(
      "stability_map: %lld steps per trial, bisection to %.3g of dt / t_c; the reference contact law: e 0.42, k_n 1.2e5 N/m, "
      "mu 0.5, mu_r 0.1\n\n| case | largest stable dt / t_c | trials | wall [s] |\n|---|---|---|---|\n",
      (long long)steps, tolerance);
  for (const Row& r : rows) {
    const auto t0 = std::chrono::steady_clock::now();
    int trials = 1;
    const double limit =
        r.single ? largest_stable<float>(r.c, steps, tolerance, trials) : largest_stable<double>(r.c, steps, tolerance, trials);
    std::printf("| %s | %.3f | %d | %.0f |\n", r.name.c_str(), limit, trials,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::fflush(stdout);
  }
  return 0;
}
