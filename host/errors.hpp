#pragma once
// The four kinds of failure a binary reports, each with its own exit code
// (README, "Exit codes"). Every message names what was wrong: the flag, key,
// file or dataset, the value and the limit it broke.
#include <stdexcept>
#include <string>

namespace mixstress {

// Exit codes of every binary: 0 success, 130 interrupted (a checkpoint or
// partial bed was written; --resume continues).
enum ExitCode : int {
  kExitUsage = 2,    // the command line: an unknown flag, a value that is not a number, out of range, not finite
  kExitInput = 3,    // an input file or scene: a scene file, a state, checkpoint or run file that is corrupt or of another scene
  kExitIo = 4,       // writing failed: a folder that is not writable, a full disk, an existing file that is not ours
  kExitPhysics = 5,  // the simulation went wrong: a particle left the vessel, an overlap past its limit, NaN
  kExitInterrupted = 130,
};

// Bad input from the user (scene file, particle data, an input file): the
// message names the value and the limit it broke.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A bad command line: a flag's value that is not a number, not finite, not an
// integer where a count is meant, or out of its range.
struct UsageError : InputError {
  using InputError::InputError;
};

// Reading or writing a file failed for a reason outside the input: the disk is
// full, a folder is not writable, HDF5 failed. The message names the file,
// the dataset and the system's reason.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The run went wrong (particle left the domain, NaN, history overflow, an
// overlap past its limit).
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A signal (Ctrl-C, SIGTERM) stopped the work between two of its steps:
// nothing is left half-written.
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The exit code of an exception caught at a binary's top level.
inline int exit_code_of(const std::exception& e) {
  if (dynamic_cast<const Interrupted*>(&e)) return kExitInterrupted;
  if (dynamic_cast<const UsageError*>(&e)) return kExitUsage;
  if (dynamic_cast<const InputError*>(&e)) return kExitInput;
  if (dynamic_cast<const IoError*>(&e)) return kExitIo;
  if (dynamic_cast<const RunError*>(&e)) return kExitPhysics;
  return kExitIo;  // std::filesystem and allocation failures
}

}  // namespace mixstress
