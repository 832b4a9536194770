// The start-up output checks and the .part writers when two processes share
// a folder (the cases of a study run side by side): a check never takes a
// name another process may be using, never removes a .part that a writer
// holds, and two writers of one table take turns.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "host/file_lock.hpp"
#include "host/hdf5_file.hpp"
#include "host/output_check.hpp"
#include "host/text_file.hpp"

namespace fs = std::filesystem;
using namespace mixstress;

namespace {

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("mixstress_output_check_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

bool never_ours(const std::string&) { return false; }

}  // namespace

// A stale .part is named and left as it is (a check that refuses the run
// must change nothing); the write replaces it.
TEST(OutputCheck, NamesAStalePartAndTheWriteReplacesIt) {
  const std::string dir = fresh_dir("stale");
  const std::string path = dir + "/run.csv";
  std::ofstream(path + ".part") << "left by a killed run";
  std::vector<std::string> notes;
  check_output_path("--output", path, never_ours, false, &notes);
  EXPECT_EQ(read_text(path + ".part"), "left by a killed run");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("interrupted write"), std::string::npos) << notes[0];
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1) << "the probe left a file";
  write_text_file(path, "a,b\n");
  EXPECT_EQ(read_text(path), "a,b\n");
  EXPECT_FALSE(fs::exists(path + ".part"));
  fs::remove_all(dir);
}

// Another case of the study is writing run.h5 (HDF5 holds run.h5.part open
// under its lock): the check leaves it, and the writer still commits.
TEST(OutputCheck, LeavesAPartThatAWriterHolds) {
  const std::string dir = fresh_dir("held");
  const std::string path = dir + "/run.h5";
  h5::File writing = h5::File::create(path);
  writing.write_scalar("value", 42.0);
  std::vector<std::string> notes;
  check_output_path("--output", path, never_ours, false, &notes);
  EXPECT_TRUE(fs::exists(path + ".part"));
  EXPECT_TRUE(notes.empty());
  writing.commit();
  EXPECT_EQ(h5::File::open(path).read_scalar<double>("value"), 42.0);
  fs::remove_all(dir);
}

// Two processes check the same outputs at the same moment (two workers of a
// study started together): neither fails on the other's probe.
TEST(OutputCheck, TwoProcessesCheckOneFolderAtOnce) {
  const std::string dir = fresh_dir("together");
  std::vector<pid_t> children;
  for (int c = 0; c < 2; ++c) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;
      try {
        for (int round = 0; round < 20000; ++round) {
          check_output_path("--output", dir + "/case_" + std::to_string(round % 2) + ".h5", never_ours, false);
          check_output_folder("--pictures", dir);
        }
      } catch (const std::exception&) {
        code = 1;
      }
      ::_exit(code);
    }
    children.push_back(pid);
  }
  for (const pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a check failed on the other process's probe";
  }
  EXPECT_EQ(fs::directory_iterator(dir), fs::directory_iterator()) << "a probe was left behind";
  fs::remove_all(dir);
}

// Two processes write one table over and over: every read finds one whole
// version, never a mixture or a truncated file, and no .part is left.
TEST(OutputCheck, TwoWritersOfOneTableTakeTurns) {
  const std::string dir = fresh_dir("table");
  const std::string path = dir + "/study.md";
  const std::string a(200000, 'a'), b(150000, 'b');
  write_text_file(path, a);
  std::vector<pid_t> children;
  for (const std::string* text : {&a, &b}) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int code = 0;
      try {
        for (int round = 0; round < 300; ++round) write_text_file(path, *text);
      } catch (const std::exception&) {
        code = 1;
      }
      ::_exit(code);
    }
    children.push_back(pid);
  }
  int torn = 0;
  for (int r = 0; r < 300; ++r) {
    const std::string seen = read_text(path);
    if (seen != a && seen != b) ++torn;
  }
  for (const pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a writer failed";
  }
  EXPECT_EQ(torn, 0);
  const std::string last = read_text(path);
  EXPECT_TRUE(last == a || last == b);
  EXPECT_FALSE(fs::exists(path + ".part"));
  fs::remove_all(dir);
}

// A run's claim on its output: a second claim is refused while the first is
// held (flock: two opens conflict in one process as in two), the lock file
// is gone when the claim ends and a stale one is taken over; a file that is
// not an empty lock file is not ours and stays.
TEST(OutputCheck, ARunClaimsItsOutput) {
  const std::string dir = fresh_dir("claim");
  const std::string out = dir + "/run.h5";
  {
    const RunOutputLock first("--output", out);
    EXPECT_TRUE(fs::exists(out + ".lock"));
    try {
      const RunOutputLock second("--output", out);
      ADD_FAILURE() << "a second claim was granted";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("--output " + out + ": another run is writing it now"), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(out + ".lock"));
  std::ofstream(out + ".lock").close();  // left by a killed run: empty, unlocked
  { const RunOutputLock again("--output", out); }
  EXPECT_FALSE(fs::exists(out + ".lock"));
  std::ofstream(out + ".lock") << "my notes";
  EXPECT_THROW(RunOutputLock("--output", out), IoError);
  EXPECT_EQ(read_text(out + ".lock"), "my notes");
  fs::remove_all(dir);
}
