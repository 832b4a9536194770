// rod_mixer --study FILE: the parametric study (host/rod_study.hpp). Each
// case runs through rod_mixer's own flags, checks and run (rod_mixer_cli.hpp)
// with its files in the study's folder; finished cases are read back,
// interrupted ones resumed; at the end the table (stdout, study.md,
// study.csv) and per factor the plots of the headline numbers against it.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "host/command_line.hpp"
#include "host/errors.hpp"
#include "host/hdf5_file.hpp"
#include "host/output_check.hpp"
#include "host/rod_mixer_run.hpp"
#include "host/rod_study.hpp"
#include "host/text_file.hpp"
#include "render/plots.hpp"
#include "scenarios/rod_mixer_cli.hpp"

namespace mixstress::rod_mixer_cli {

void add_study_flags(CLI::App& app, StudyFlags& f) {
  app.add_option("--study", f.file,
                 "run the parametric study of this file (TOML: [reference] flags over the defaults, [factors] flag = [values], one "
                 "factor at a time); run again to resume it")
      ->check(existing_input_file())
      ->group("Study");
  app.add_option("--study-dir", f.dir, "folder of the study's runs, table and plots [default: <study file stem>_runs]")->group("Study");
  app.add_option("--study-cases", f.cases,
                 "run only these cases (comma-separated names, e.g. rpm_60,fill-kg_0.1): a study shared out over machines or "
                 "sessions; the others are read back when finished and otherwise left out of the table")
      ->delimiter(',')
      ->group("Study");
}

namespace {

// The flags a study manages itself, or that would make its cases differ from
// what its file says.
bool study_owns(const std::string& flag) {
  return flag == "output" || flag == "settled" || flag == "resume" || flag == "scene" || flag == "study" || flag == "study-dir" ||
         flag == "overwrite" || flag == "pictures" || flag == "stop-after-samples" || flag == "stop-after-spinup-steps" ||
         flag == "stop-after-settle-steps" || flag == "bench-steps";
}

// The case's options: its flags parsed as on a command line, with its files.
Options case_options(const std::string& study_file, const RodStudyCase& c, const std::string& dir, const std::string& settled,
                     const Options& given) {
  std::vector<std::string> args;
  for (const std::string& a : c.args)  // (--threads on the command line overrides the file's)
    if (given.threads <= 0 || a.rfind("--threads=", 0) != 0) args.push_back(a);
  args.push_back("--output=" + (std::filesystem::path(dir) / (c.name + ".h5")).string());
  args.push_back("--settled=" + settled);
  if (given.threads > 0) args.push_back(fmt::format("--threads={}", given.threads));
  args.push_back(fmt::format("--checkpoint-minutes={}", given.checkpoint_minutes));
  if (given.no_pictures) args.push_back("--no-pictures");
  const std::string ckpt = (std::filesystem::path(dir) / (c.name + ".checkpoint.h5")).string();
  if (std::filesystem::exists(ckpt)) args.push_back("--resume=" + ckpt);  // an interrupted case goes on
  CLI::App app;
  Options o;
  add_flags(app, o);
  std::reverse(args.begin(), args.end());  // CLI11 takes a vector last-first
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    throw InputError(fmt::format("--study {}: case {}: {}", study_file, c.name, e.what()));  // (its values are the file's)
  }
  derive_inputs(o);
  return o;
}

// A finished case's headline numbers alone, beside its run file: a few kB
// that outlive the run files (a study spread over machines or sessions
// keeps them, docs/rods.md), read back as the case when its run file is gone.
std::string summary_path_of(const Options& o) { return std::filesystem::path(o.output).replace_extension(".summary.h5").string(); }

// The summary group of a run file or summary file that holds this case.
bool read_summary_of(const std::string& path, const Options& o, RodRunSummary& s) {
  if (!std::filesystem::exists(path)) return false;
  try {
    const h5::File f = h5::File::open(path);
    if (!f.has("summary") || !f.has("run_key") || f.read_string("run_key") != rod_mixer_run_key(o.c)) return false;
    s = read_rod_run_summary(f);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// A summary file of some rod_mixer case (ours to replace), or none there.
bool summary_replaceable(const std::string& path) {
  if (!std::filesystem::exists(path)) return true;
  try {
    const h5::File f = h5::File::open(path);
    return f.has("summary") && f.has("run_key") && f.read_string("run_key").rfind("rod_mixer run ", 0) == 0;
  } catch (const std::exception&) {
    return false;
  }
}

// The finished case's headline numbers, from its run file (writing its
// summary file beside it) or, when that is gone, from its summary file.
// Returns the file read, empty if the case is not finished.
std::string read_finished(const Options& o, RodRunSummary& s) {
  const std::string summary = summary_path_of(o);
  if (!read_summary_of(o.output, o, s)) return read_summary_of(summary, o, s) ? summary : std::string();
  if (RodRunSummary kept; !read_summary_of(summary, o, kept)) {
    if (!summary_replaceable(summary))
      throw IoError(fmt::format("{} exists and is not a case summary of rod_mixer: move it to finish the study", summary));
    h5::File f = h5::File::create(summary);
    f.write_string("run_key", rod_mixer_run_key(o.c));
    write_rod_run_summary(f, s);
    f.commit();
  }
  return o.output;
}

bool study_plots(const RodStudyPlan& plan, const std::vector<RodStudyRow>& rows, const std::string& dir) {
  bool all = true;
  for (const std::string& factor : plan.factors) {
    std::vector<const RodStudyRow*> pts;
    for (const RodStudyRow& r : rows)
      if (r.c->factor == factor || r.c->factor.empty()) pts.push_back(&r);
    const auto x_of = [&](const RodStudyRow* r) { return r->c->factor.empty() ? plan.reference_value.at(factor) : r->c->value; };
    if (pts.empty()) {  // (a study shared out, --study-cases: none of this factor's cases here yet)
      std::printf("study: no finished case of %s yet: its plots are not drawn\n", factor.c_str());
      continue;
    }
    std::sort(pts.begin(), pts.end(), [&](auto* a, auto* b) { return x_of(a) < x_of(b); });
    const auto series = [&](const std::string& name, double (*y)(const RodRunSummary&), double r, double g, double b, bool right) {
      render::PlotSeries s{name, {}, {}, r, g, b, false, right};
      for (const RodStudyRow* p : pts) s.x.push_back(x_of(p)), s.y.push_back(y(p->s));
      return s;
    };
    render::PlotSpec stress;
    stress.title = "rod mixer study: the largest stress per rod-sample against " + factor;
    stress.x_title = factor, stress.y_title = "stress [Pa]", stress.y_right_title = "Weibull k [-]";
    stress.series = {series(
                         "mean", [](const RodRunSummary& s) { return s.mean_Pa; }, 0.1, 0.3, 0.8, false),
                     series(
                         "99th percentile", [](const RodRunSummary& s) { return s.p99_Pa; }, 0.8, 0.2, 0.1, false),
                     series(
                         "Weibull scale", [](const RodRunSummary& s) { return s.weibull_scale_Pa; }, 0.2, 0.6, 0.2, false),
                     series(
                         "Weibull shape k (right)", [](const RodRunSummary& s) { return s.weibull_shape; }, 0.5, 0.5, 0.5, true)};
    render::PlotSpec torque;
    torque.title = "rod mixer study: mean impeller torque against " + factor;
    torque.x_title = factor, torque.y_title = "torque [N m]", torque.y_right_title = "tail in front of a blade [%]";
    torque.series = {
        series(
            "mean torque", [](const RodRunSummary& s) { return s.mean_torque_Nm; }, 0.1, 0.3, 0.8, false),
        series(
            "tail in front of a blade (right)", [](const RodRunSummary& s) { return 100 * s.front_high; }, 0.8, 0.2, 0.1, true)};
    for (auto* spec : {&stress, &torque}) {
      const std::string path =
          (std::filesystem::path(dir) / fmt::format("study_{}_{}.png", factor, spec == &stress ? "stress" : "torque")).string();
      try {
        render::write_plot(*spec, path);
        std::printf("picture: %s\n", path.c_str());
      } catch (const Interrupted&) {
        throw;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "rod_mixer: error: %s not drawn: %s\n", path.c_str(), e.what());
        all = false;
      }
    }
  }
  return all;
}

// Every name of --study-cases is a case of the plan.
void check_study_cases(const RodStudyPlan& plan, const StudyFlags& f) {
  for (const std::string& name : f.cases)
    if (std::none_of(plan.cases.begin(), plan.cases.end(), [&](const RodStudyCase& c) { return c.name == name; })) {
      std::string names;
      for (const RodStudyCase& c : plan.cases) names += (names.empty() ? "" : ", ") + c.name;
      throw UsageError(fmt::format("--study-cases: '{}' is no case of {} (its cases: {})", name, f.file, names));
    }
}

}  // namespace

bool wants_study(const StudyFlags& f) {
  if (f.file.empty() && (!f.cases.empty() || !f.dir.empty()))
    throw UsageError(
        fmt::format("{} without --study FILE: it chooses among a study's cases", f.dir.empty() ? "--study-cases" : "--study-dir"));
  return !f.file.empty();
}

int run_study(const CLI::App& app, const StudyFlags& f, const Options& given) {
  if (app.get_option("--scene")->count() > 0)  // (its keys would count as flags given, below)
    throw UsageError("--scene with --study: a study's flags go in its file's [reference] (or [factors])");
  for (const CLI::Option* opt : app.get_options())
    if (opt->count() > 0 && !opt->get_lnames().empty()) {
      const std::string n = opt->get_lnames().front();
      if (n != "study" && n != "study-dir" && n != "study-cases" && n != "threads" && n != "checkpoint-minutes" && n != "no-pictures")
        throw UsageError(fmt::format("--{} with --study: a study's flags go in its file's [reference] (or [factors])", n));
    }
  const RodStudyPlan plan = read_rod_study(f.file, [&](const std::string& k) {
    if (study_owns(k)) throw InputError(fmt::format("--study {}: {} is set by the study itself", f.file, k));
    try {
      return app.get_option("--" + k)->get_default_str();
    } catch (const CLI::OptionNotFound&) {
      throw InputError(fmt::format("--study {}: unknown key '{}' (the keys are rod_mixer's flags without the dashes)", f.file, k));
    }
  });
  const std::string dir = f.dir.empty() ? std::filesystem::path(f.file).stem().string() + "_runs" : f.dir;
  check_study_cases(plan, f);
  const auto chosen = [&](const RodStudyCase& c) { return f.cases.empty() || std::count(f.cases.begin(), f.cases.end(), c.name) > 0; };
  std::map<std::string, std::string> settled_of_key;  // cases that settle alike share the bed
  std::vector<Options> opts;
  for (const RodStudyCase& c : plan.cases) {  // every case's flags checked before the folder is made
    const Options o = case_options(f.file, c, dir, "", given);
    const std::string key = rod_mixer_settled_key(o.c);
    if (!settled_of_key.count(key)) settled_of_key[key] = (std::filesystem::path(dir) / (c.name + "_settled.h5")).string();
    opts.push_back(case_options(f.file, c, dir, settled_of_key[key], given));
  }
  std::filesystem::create_directories(dir);
  if (!given.no_pictures) check_picture_folder("--study-dir", dir);  // (its plots)
  const std::string md = (std::filesystem::path(dir) / "study.md").string(), csv = (std::filesystem::path(dir) / "study.csv").string();
  check_output_path(
      "--study-dir (the study's table)", md, [](const std::string& p) { return text_starts_with(p, "| case | rods |"); }, false);
  check_output_path(
      "--study-dir (the study's table)", csv, [](const std::string& p) { return text_starts_with(p, "case,factor,value"); }, false);
  for (Options probe : opts) {  // and their scenes and files before the first runs
    probe.no_pictures = true;   // (a case's pictures folder is made when it runs)
    prepare(probe);
    if (!summary_replaceable(summary_path_of(probe)))
      throw IoError(
          fmt::format("{} exists and is not a case summary of rod_mixer; the study would replace it: move it", summary_path_of(probe)));
  }
  std::printf("study %s: %zu cases in %s\n", f.file.c_str(), plan.cases.size(), dir.c_str());
  std::vector<RodStudyRow> rows;
  std::string left_out, incomplete;
  for (std::size_t k = 0; k < plan.cases.size(); ++k) {
    const RodStudyCase& c = plan.cases[k];
    Options o = opts[k];
    RodRunSummary s;
    if (const std::string from = read_finished(o, s); !from.empty()) {
      std::printf("case %zu/%zu %s: finished, read back from %s\n", k + 1, plan.cases.size(), c.name.c_str(), from.c_str());
    } else if (!chosen(c)) {
      std::printf("case %zu/%zu %s: not finished and not in --study-cases: left out\n", k + 1, plan.cases.size(), c.name.c_str());
      left_out += (left_out.empty() ? "" : ", ") + c.name;
      continue;
    } else {
      std::printf("\ncase %zu/%zu %s: %s\n", k + 1, plan.cases.size(), c.name.c_str(), o.resume.empty() ? "running" : "resuming");
      prepare(o);  // (its pictures folder made now: none for the cases read back or left out)
      if (const int rc = run(o); rc == kExitIo) {
        incomplete += (incomplete.empty() ? "" : ", ") + c.name;  // finished: its pictures or page failed
      } else if (rc != 0) {
        std::fprintf(stderr, "rod_mixer: study interrupted in case %s; run the same command again to resume it\n", c.name.c_str());
        return rc;
      }
      if (read_finished(o, s).empty()) throw InputError(fmt::format("study case {}: {} was not written", c.name, o.output));
    }
    rows.push_back({&c, s});
  }
  const std::string table =
      rod_study_table(rows) + (left_out.empty() ? "" : "\nNot in this table (not finished, not in --study-cases): " + left_out + ".\n");
  std::printf("\nstudy %s, %zu of %zu cases:\n%s", f.file.c_str(), rows.size(), plan.cases.size(), table.c_str());
  write_text_file(md, table);
  write_text_file(csv, rod_study_csv(rows));
  if (!given.no_pictures && !study_plots(plan, rows, dir))
    incomplete += (incomplete.empty() ? "" : ", ") + std::string("the study's plots");
  if (incomplete.empty()) return 0;
  std::fprintf(stderr, "rod_mixer: pictures or pages failed (above): %s; the run files and the table are complete\n", incomplete.c_str());
  return kExitIo;
}

}  // namespace mixstress::rod_mixer_cli
