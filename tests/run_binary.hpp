#pragma once
// Runs a binary of the project as a user would (in a folder, one thread, no
// DISPLAY) and keeps its exit code, stdout and stderr apart.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace mixstress::testing {

struct Outcome {
  int rc = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs `binary args` in `dir` (one thread), stdout and stderr apart.
inline Outcome run(const std::string& binary, const std::string& args, const std::filesystem::path& dir, const std::string& prefix = "") {
  const std::string cmd =
      "cd " + dir.string() + " && " + prefix + "env -u DISPLAY OMP_NUM_THREADS=1 " + binary + " " + args + " > out.txt 2> err.txt";
  const int status = std::system(cmd.c_str());
  Outcome o;
  o.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.out = slurp(dir / "out.txt");
  o.err = slurp(dir / "err.txt");
  return o;
}

inline bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Files in dir other than the test's own out.txt / err.txt.
inline int files_left(const std::filesystem::path& dir) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.path().filename() != "out.txt" && e.path().filename() != "err.txt";
  return n;
}

}  // namespace mixstress::testing
