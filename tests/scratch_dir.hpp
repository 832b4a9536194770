#pragma once
// A fresh directory for one test's files under the system's temporary
// directory, named with the process id so that the suites of two checkouts
// (a developer's and CI's) can run side by side on one machine without
// removing each other's files. Removed when the test binary exits, unless
// MIXSTRESS_KEEP_TEST_FILES is set (to look at a failed test's files).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace mixstress::testing {

struct ScratchDirs {
  std::vector<std::filesystem::path> made;
  ~ScratchDirs() {
    if (std::getenv("MIXSTRESS_KEEP_TEST_FILES")) return;
    for (const auto& d : made) {
      std::error_code ignored;
      std::filesystem::remove_all(d, ignored);
    }
  }
};

inline std::filesystem::path scratch_dir(const std::string& name) {
  static ScratchDirs dirs;
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("mixstress_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  dirs.made.push_back(d);
  return d;
}

}  // namespace mixstress::testing
