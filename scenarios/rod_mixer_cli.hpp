#pragma once
// rod_mixer's options and the steps of one run, shared by the single run
// (rod_mixer.cpp) and the parametric study (rod_mixer_study.cpp), which
// runs each case through the same flags, checks and run.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "host/rod_mixer.hpp"
#include "host/rod_simulation.hpp"

namespace mixstress {
struct RodMixerRunState;
struct RodStressSummary;
struct RodRunSummary;
}  // namespace mixstress

namespace mixstress::rod_mixer_cli {

using Model = SpringDashpotFriction;
using Sim = RodSimulation<double, Model>;

struct Options {
  RodMixerConfig c;
  double diameter_mm = 3, rpm = 30, fill_kg = 0.16, sample_ms = 1;
  int threads = 0;
  std::string output = "rod_mixer.h5", settled = "rod_mixer_settled.h5", resume;
  double checkpoint_minutes = 30;
  std::int64_t stop_after_samples = -1, stop_after_spinup_steps = -1, stop_after_settle_steps = -1, bench_steps = 0;
  bool overwrite = false, no_pictures = false;
  bool inputs_are_flags = false;  // no scene or study file: a stress setting out of its rule is a usage error (2), not an input error (3)
  std::string pictures;
};

void add_flags(CLI::App& app, Options& o);
void derive_inputs(Options& o);  // the config's fields from the flags' units
void prepare(Options& o);        // the derived inputs and every check, before any file is touched
int run(Options& o);             // 0, or kExitInterrupted (the checkpoint holds the run)
std::string checkpoint_path_of(const Options& o);
// The end of a run (rod_mixer_pictures.cpp): the pictures into --pictures,
// their files in `files`, and the page beside the run file; each false after
// a failure, named on stderr (the run file holds the data); the pictures
// throw Interrupted once a signal has come (render::set_stop_flag).
bool draw_pictures(const Options& o, Sim& sim, int body, const RodMixerRunState& st, const RodStressSummary& sum,
                   std::vector<std::string>& files);
bool write_report(const Options& o, const RodRunSummary& head, const std::string& tables, const std::vector<std::string>& pictures);

struct StudyFlags {
  std::string file, dir;
  std::vector<std::string> cases;  // --study-cases: run only these (others read back if finished)
};
void add_study_flags(CLI::App& app, StudyFlags& f);
int run_study(const CLI::App& app, const StudyFlags& f, const Options& given);
// Whether the command is a study; UsageError for a study flag without --study.
bool wants_study(const StudyFlags& f);

}  // namespace mixstress::rod_mixer_cli
