#pragma once
// What every binary's command line shares: the number check as a CLI11
// validator (CLI11's own Range lets NaN through and prints its bounds to
// every digit), and parsing that ends with the usage exit code and the
// message on stderr.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "errors.hpp"
#include "number_check.hpp"

namespace mixstress {

// Checks the flag's text before CLI11 converts it: "fast", "nan", "inf",
// "1.5" for a count and values out of range are refused with the flag's name,
// the value and the allowed range.
inline CLI::Validator number_validator(const NumberRule& rule) {
  return CLI::Validator([rule](std::string& text) { return number_text_violation(text, rule); }, rule.describe());
}

// A number option checked by `rule`.
template <class X>
CLI::Option* add_number(CLI::App& app, const std::string& flag, X& value, const std::string& help, const NumberRule& rule) {
  return app.add_option(flag, value, help)->check(number_validator(rule));
}

// A path option that must not be empty when given ("--csv ''").
inline CLI::Validator non_empty_path() {
  return CLI::Validator([](std::string& s) { return s.empty() ? std::string("an empty path is not a file name") : std::string(); }, "PATH");
}

// The OpenMP runtime's thread count from the environment, when the
// binaries' --threads is not given: a value that is not a list of positive
// integers ("-3", "abc") makes it assert or exhaust the heap, so it is
// refused by name first. "" if fine, else the message.
inline std::string omp_num_threads_violation(const char* value) {
  if (!value || !*value) return {};  // (set but empty: the runtime's default, as unset)
  const std::string v = value;
  bool ok = true;
  for (std::size_t start = 0; ok;) {  // each comma-separated entry: 1 to 4 digits, not 0
    const std::size_t end = std::min(v.find(',', start), v.size());
    const std::string entry = v.substr(start, end - start);
    ok = !entry.empty() && entry.size() <= 4 && entry.find_first_not_of("0123456789") == std::string::npos && std::stoi(entry) >= 1;
    if (end == v.size()) break;
    start = end + 1;
  }
  if (ok) return {};
  return "the environment's OMP_NUM_THREADS = '" + v +
         "' is not a thread count: a positive integer up to 9999 (or a comma-separated list of them): unset it, or set it to the threads wanted";
}

// Parses the command line: -1 to go on, else the code to exit with (0 after
// --help; kExitUsage after a bad command line or environment, whose message
// went to stderr).
inline int parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
    if (const std::string bad = omp_num_threads_violation(std::getenv("OMP_NUM_THREADS")); !bad.empty()) {
      const std::string name = app.get_name(), base = name.substr(name.find_last_of('/') + 1);  // (argv[0])
      std::fprintf(stderr, "%s: error: %s\n", base.c_str(), bad.c_str());
      return kExitUsage;
    }
    return -1;
  } catch (const CLI::ConfigError& e) {
    // CLI11 says "INI was not able to parse KEY" of a key that is no option.
    const std::string what = e.what(), stock = "INI was not able to parse ";
    if (what.rfind(stock, 0) != 0) return app.exit(e) == 0 ? 0 : kExitUsage;
    std::fprintf(stderr, "%s: unknown key '%s' (the keys are the flags' names without the dashes: see --help)\n",
                 app.get_config_ptr() ? app.get_config_ptr()->as<std::string>().c_str() : "scene file", what.substr(stock.size()).c_str());
    return kExitUsage;
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
}

}  // namespace mixstress
