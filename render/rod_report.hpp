#pragma once
// The report page of a rod mixer run (the same page code as the agitated
// bed's, html_page.hpp): the headline numbers, the run's tables as printed,
// its pictures and the provenance. The scenario passes what it has in memory.
#include <string>
#include <utility>
#include <vector>

#include "host/rod_run_summary.hpp"

namespace mixstress::render {

struct RodReportData {
  std::string run_file;                                         // the run's HDF5 file (its name is the title)
  std::vector<std::pair<std::string, std::string>> headline;    // quantity, value with its unit
  std::string tables;                                           // the run's report as printed on stdout
  std::vector<std::string> pictures;                            // the PNGs drawn (any folder)
  std::vector<std::pair<std::string, std::string>> provenance;  // version, revision, threads, machine ...
};

// The headline rows of a run's summary (stresses, Weibull tail, where the
// largest sits, torque, wall time), with units.
std::vector<std::pair<std::string, std::string>> rod_headline(const RodRunSummary& s);

// Writes the page (via .part, renamed when complete), linking the pictures
// relative to it.
void write_rod_report(const RodReportData& d, const std::string& report_path);

}  // namespace mixstress::render
