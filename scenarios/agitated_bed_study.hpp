// The trade study's driver (agitated_bed --study FILE, host/bed_study.hpp):
// included by agitated_bed.cpp after its case runner (run_case,
// check_case_outputs, Flags), inside its anonymous namespace.
//
// Each variant is an ordinary run into <study dir>/<name>.h5: a finished
// one (its run file of the same inputs) is read back, an interrupted one
// continues from its checkpoint. Under mpirun the variants are shared out
// by rank (k % size); a variant that starts from the common steady state
// waits for the reference to write it; rank 0 writes the table when every
// run file is there (the file system is the only channel: no MPI library).
// Each finished variant also leaves <name>.summary.h5 (its run file without
// the snapshots), which stands for it when the run file is gone.

// The file that holds the finished case: its run file, else its summary
// (both of these very inputs), else none (""). A file there that cannot be
// read (truncated, not HDF5) holds nothing: a good summary still counts, and
// before a run the output checks refuse the file by name.
std::string study_case_file(const BedConfig& c) {
  for (const std::string& p : {c.output, run_summary_path(c.output)}) try {
      if (std::filesystem::exists(p) && RunFileReader(p).run_key() == run_key(c)) return p;
    } catch (const std::exception&) {
    }
  return {};
}
bool study_case_done(const BedConfig& c) { return !study_case_file(c).empty(); }

// A finished case's summary, written from its run file when it is missing
// or of other inputs (a run cut off between the two files, or one finished
// by a version that wrote none); a file there that is not ours is kept.
void keep_summary(const BedConfig& c) {
  const std::string s = run_summary_path(c.output);
  if (std::filesystem::exists(s) && !is_run_file(s)) {
    spdlog::warn("study: {} is not a run file of this program: no summary of {} is written", s, c.output);
    return;
  }
  if (!std::filesystem::exists(s) || RunFileReader(s).run_key() != run_key(c)) write_run_summary(c.output);
}

void check_study_case_outputs(const BedConfig& c, const std::string& resume, bool overwrite) {
  check_case_outputs(c, resume, overwrite, true, {});
  check_output_path("--study-dir (a variant's summary)", run_summary_path(c.output), is_run_file, overwrite);
}

// Until ready() (another rank's file written), a line a minute.
void wait_until(const std::function<bool()>& ready, const std::string& path, const std::string& what) {
  for (int k = 0; !ready(); ++k) {
    if (k % 12 == 0) spdlog::info("study: waiting for {} ({})", what, path);
    std::this_thread::sleep_for(std::chrono::seconds(5));
  }
}

// One variant's run (or its reading back); the exit code of the run.
// needs_steady: a variant still to run starts from the common steady state.
int run_study_case(const BedStudyVariant& v, bool is_reference, const std::string& steady, const std::string& steady_key, bool overwrite,
                   bool needs_steady) {
  if (const std::string done = study_case_file(v.cfg); !done.empty()) {
    if (done == v.cfg.output) keep_summary(v.cfg);
    if (!(is_reference && needs_steady && state_key(steady) != steady_key)) {
      spdlog::info("study: {} is done ({}), read back", v.name, done);
      return 0;
    }
    // Its steady state is gone (or is another scene's) and a variant needs
    // it: run the reference again, which gives its bits again.
    spdlog::info("study: {} is done ({}) but the common steady state is not there: running it again", v.name, done);
  }
  std::string resume = own_checkpoint(v.cfg);
  StudyRole role;
  role.write_summary = true;
  if (is_reference) role.steady_state_path = steady;
  if (resume.empty() && v.from_steady_state) {
    wait_until([&] { return state_key(steady) == steady_key; }, steady, "the reference's steady state");
    resume = steady;
    role.resume_key = steady_key;
  }
  spdlog::info("study: {} -> {} ({}{})", v.name, v.cfg.output,
               is_reference ? "the reference" : (v.from_steady_state ? "from the common steady state" : "its own settling and spin-up"),
               v.changes.empty() ? "" : "; " + v.changes);
  check_study_case_outputs(v.cfg, resume == steady ? std::string() : resume, overwrite);
  return run_case(v.cfg, resume, true, {}, role).exit_code;
}

int run_study(const BedConfig& cfg, const Flags& f) {
  check_output_folder("--study-dir", f.study_dir);   // (its runs)
  check_picture_folder("--study-dir", f.study_dir);  // (its plots)
  const std::vector<BedStudyVariant> plan = read_bed_study(f.study, cfg, f.study_dir);
  const StudyRank me = study_rank();
  const std::string steady = (std::filesystem::path(f.study_dir) / "reference_steady_state.h5").string();
  const std::string steady_key = steady_state_key(plan[0].cfg);
  const std::string csv = (std::filesystem::path(f.study_dir) / "study.csv").string();
  const std::string md = (std::filesystem::path(f.study_dir) / "study.md").string();
  if (me.rank == 0) {
    check_output_path(
        "--study-dir (the common steady state)", steady,
        [](const std::string& p) { return state_key(p).rfind("agitated-bed steady state", 0) == 0; }, f.overwrite);
    check_output_path(
        "--study-dir (the study's table)", csv, [](const std::string& p) { return text_starts_with(p, kStudyCsvHeader); }, f.overwrite);
    check_output_path(
        "--study-dir (the study's table)", md, [](const std::string& p) { return text_starts_with(p, "| variant | changes |"); },
        f.overwrite);
  }
  for (std::size_t k = 0; k < plan.size(); ++k)
    spdlog::info("study: {:<24} {:<34} {}{}", plan[k].name,
                 k == 0                      ? "the reference"
                 : plan[k].from_steady_state ? "from the common steady state"
                                             : "own settling and spin-up",
                 plan[k].changes, me.size > 1 ? fmt::format(" [rank {}]", int(k) % me.size) : "");
  // Every case's outputs before any case runs: a refusal hours in would
  // leave a study half done for a file that was there from the start.
  for (std::size_t k = 0; k < plan.size(); ++k)
    if (int(k) % me.size == me.rank && !study_case_done(plan[k].cfg))
      check_study_case_outputs(plan[k].cfg, own_checkpoint(plan[k].cfg), f.overwrite);
  bool needs_steady = false;
  for (std::size_t k = 1; k < plan.size(); ++k) needs_steady = needs_steady || (plan[k].from_steady_state && !study_case_done(plan[k].cfg));
  for (std::size_t k = 0; k < plan.size(); ++k)
    if (int(k) % me.size == me.rank)
      if (const int rc = run_study_case(plan[k], k == 0, steady, steady_key, f.overwrite, needs_steady); rc != 0) return rc;
  if (me.rank != 0) return 0;
  std::vector<BedStudyRow> rows;
  std::vector<std::string> changes;
  for (std::size_t k = 0; k < plan.size(); ++k) {
    wait_until([&] { return study_case_done(plan[k].cfg); }, plan[k].cfg.output, "variant " + plan[k].name + " of another rank");
    rows.push_back(
        bed_study_row(plan[k].name, k > 0 && plan[k].from_steady_state, study_case_file(plan[k].cfg), study_case_file(plan[0].cfg)));
    changes.push_back(plan[k].changes);
  }
  write_text_file(csv, bed_study_csv(rows));
  write_text_file(md, bed_study_markdown(rows, changes));
  std::printf("%s", bed_study_markdown(rows, changes).c_str());
  std::printf("study: %zu variants; tables %s, %s\n", plan.size(), csv.c_str(), md.c_str());
  return 0;
}
