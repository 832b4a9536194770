#pragma once
// What every binary's command line shares: the number check as a CLI11
// validator (CLI11's own Range lets NaN through and prints its bounds to
// every digit), and parsing that ends with the usage exit code and the
// message on stderr.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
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

// An input file option (a scene or study file): a missing one is an input
// error (kExitInput, parse_command_line tells it by this message), not a
// usage error.
inline constexpr const char* kNoSuchInputFile = "no such file: ";
inline constexpr const char* kNotAnInputFile = "not a file: ";
inline CLI::Validator existing_input_file() {
  return CLI::Validator(
      [](std::string& s) {
        std::error_code ec;
        if (std::filesystem::is_regular_file(s, ec)) return std::string();
        return std::string(std::filesystem::exists(s, ec) ? kNotAnInputFile : kNoSuchInputFile) + s;
      },
      "FILE");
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

namespace detail {
// The flag a CLI11 error names ("--rpm: ..." gives "--rpm"), or "".
inline std::string flag_of_error(const std::string& what) {
  const std::size_t colon = what.find(": ");
  return what.rfind("--", 0) == 0 && colon != std::string::npos ? what.substr(0, colon) : std::string();
}
inline bool on_command_line(const std::string& flag, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == flag || a.rfind(flag + "=", 0) == 0) return true;
  }
  return false;
}
}  // namespace detail

// Parses the command line: -1 to go on, else the code to exit with (0 after
// --help; kExitUsage after a bad command line or environment, kExitInput
// after a bad scene file (--scene, a set_config option): missing, an
// unknown key, or a value it sets, i.e. one whose flag the command line does
// not give (the command line overrides the file); the message on stderr).
inline int parse_command_line(CLI::App& app, int argc, char** argv) {
  const std::string name = argc > 0 ? argv[0] : "", base = name.substr(name.find_last_of('/') + 1);
  const CLI::Option* scene = app.get_config_ptr();
  const auto scene_path = [&] { return scene && scene->count() > 0 ? scene->as<std::string>() : std::string("scene file"); };
  try {
    app.parse(argc, argv);
    if (const std::string bad = omp_num_threads_violation(std::getenv("OMP_NUM_THREADS")); !bad.empty()) {
      std::fprintf(stderr, "%s: error: %s\n", base.c_str(), bad.c_str());
      return kExitUsage;
    }
    return -1;
  } catch (const CLI::ConfigError& e) {
    // CLI11 says "INI was not able to parse KEY" of a key that is no option.
    const std::string what = e.what(), stock = "INI was not able to parse ";
    if (what.rfind(stock, 0) != 0) {  // the file's syntax or a value (scene_config.hpp)
      std::fprintf(stderr, "%s: error: %s: %s\n", base.c_str(), scene_path().c_str(), what.c_str());
      return kExitInput;
    }
    std::fprintf(stderr, "%s: error: %s: unknown key '%s' (the keys are the flags' names without the dashes: see --help)\n", base.c_str(),
                 scene_path().c_str(), what.substr(stock.size()).c_str());
    return kExitInput;
  } catch (const CLI::ParseError& e) {
    const std::string what = e.what(), flag = detail::flag_of_error(what);
    if (scene && scene->count() > 0 && what.find("This option is not allowed in a configuration file") != std::string::npos) {
      std::fprintf(stderr, "%s: error: %s: %s\n", base.c_str(), scene_path().c_str(), what.c_str());  // (CLI11's "KEY: This option...")
      return kExitInput;
    }
    if (!flag.empty() && e.get_exit_code() != 0) {
      const std::string reason = what.substr(flag.size() + 2);
      if (reason.rfind(kNoSuchInputFile, 0) == 0 || reason.rfind(kNotAnInputFile, 0) == 0) {
        std::fprintf(stderr, "%s: error: %s\n", base.c_str(), what.c_str());
        return kExitInput;
      }
      if (scene && scene->count() > 0 && !detail::on_command_line(flag, argc, argv)) {
        std::fprintf(stderr, "%s: error: %s: %s (the scene file's key %s)\n", base.c_str(), scene_path().c_str(), what.c_str(),
                     flag.substr(2).c_str());
        return kExitInput;
      }
    }
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
}

}  // namespace mixstress
