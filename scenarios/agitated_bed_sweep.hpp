// The d_med sweep's driver (agitated_bed --sweep-d-med-mm): included by
// agitated_bed.cpp after its case runner (run_case, check_case_outputs,
// Flags), inside its anonymous namespace, as agitated_bed_study.hpp is.

// The case's checkpoint if it holds this very run (an interrupted case).
std::string own_checkpoint(const BedConfig& c) {
  const std::string ckpt = checkpoint_path_of(c);
  return state_key(ckpt) == run_key(c) ? ckpt : std::string();
}

// The sweep: one run per median diameter (everything else as given), each
// into its own file; a case whose file exists with the same inputs is read
// back, one with a checkpoint continues from it.
int run_sweep(const BedConfig& cfg, const Flags& f) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::filesystem::path out(cfg.output);
  const std::string csv = (out.parent_path() / (out.stem().string() + "_sweep.csv")).string();
  check_output_path(
      "--output (the sweep's table)", csv, [](const std::string& p) { return text_starts_with(p, kSweepCsvHeader); }, f.overwrite);
  std::vector<BedConfig> runs;
  std::vector<SweepCase> cases;
  for (double d_mm : f.sweep_d_med_mm) {
    BedConfig one = cfg;
    one.sizes.median_diameter_m = d_mm * 1e-3;
    validate_bed_config(one);
    one.output = (out.parent_path() / fmt::format("{}_d{:g}mm.h5", out.stem().string(), d_mm)).string();
    runs.push_back(one);
    cases.push_back({d_mm, one.output, {}, 0, 0});
  }
  // Every case's files before the first runs (a refusal in the third case
  // would otherwise come hours in).
  for (std::size_t k = 0; k < runs.size(); ++k)
    if (SweepCase probe = cases[k]; !read_sweep_case(runs[k].output, run_key(runs[k]), probe))
      check_case_outputs(runs[k], own_checkpoint(runs[k]), f.overwrite, f.no_pictures, {});
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const BedConfig& one = runs[k];
    SweepCase& sc = cases[k];
    if (read_sweep_case(one.output, run_key(one), sc)) {
      spdlog::info("sweep: d_med {:g} mm already done ({}), read back", sc.d_med_mm, one.output);
    } else {
      spdlog::info("sweep: d_med {:g} mm -> {}", sc.d_med_mm, one.output);
      for (const auto& w : scene_warnings(one)) spdlog::warn("{}", w);
      const std::string resume_case = own_checkpoint(one);
      check_case_outputs(one, resume_case, f.overwrite, f.no_pictures, {});
      const CaseOutcome o = run_case(one, resume_case, f.no_pictures);
      if (o.exit_code != 0) return o.exit_code;
      if (!read_sweep_case(one.output, run_key(one), sc)) throw RunError("sweep: cannot read back " + one.output);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  write_sweep_csv(csv, cases);
  std::printf("%s", sweep_tables(cases).c_str());
  double runs_s = 0;
  for (const auto& c : cases) runs_s += c.wall_s;
  std::printf("sweep: %zu cases in %s, %.0f s of run wall time in all (%.0f s in this invocation); table %s\n", cases.size(),
              cfg.precision.c_str(), runs_s, wall, csv.c_str());
  return 0;
}
