#pragma once
// The report of an agitated-bed run: one static HTML page next to the run
// file (<stem>_report.html) that answers the question (attrition per
// revolution, where the stress is, whether the run was sound), with the
// scene, the run's phases, the pictures and the provenance; pictures by
// relative links into the run's picture folder.
#include <string>
#include <vector>

namespace mixstress::render {

// "<dir of run>/<stem of run>_report.html".
std::string default_report_path(const std::string& run_path);

// Writes the page (via .part, renamed when complete) linking this run's
// pictures as drawn (write_default_pictures' list; other files in their
// folder, an earlier run's, are not linked); InputError if the run file
// cannot be read.
void write_run_report(const std::string& run_path, const std::vector<std::string>& pictures, const std::string& report_path);

// For the end of a simulation: never throws, reports on stderr, true on success.
bool write_run_report_or_warn(const std::string& run_path, const std::vector<std::string>& pictures);

}  // namespace mixstress::render
