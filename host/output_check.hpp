#pragma once
// Every output path is checked before any work is done: its folder exists
// and takes a new file, the path is not a folder, and a file already there is
// ours to replace (a run file, state or table this program wrote) unless the
// user says --overwrite. A run that would fail at its final write fails at
// start-up instead, and no file that is not ours is overwritten or deleted.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "errors.hpp"
#include "hdf5_file.hpp"
#include "png_tag.hpp"

namespace mixstress {

// The scene key stored in a state file (state, checkpoint, settled bed), or
// "" if the file is not one of ours.
inline std::string stored_scene_key(const std::string& path) {
  try {
    const h5::File f = h5::File::open(path);
    return f.has("scene_key") ? f.read_string("scene_key") : std::string();
  } catch (const std::exception&) {
    return {};
  }
}

// Whether path is an agitated-bed run file.
inline bool is_run_file(const std::string& path) {
  try {
    const h5::File f = h5::File::open(path);
    return f.has("provenance/run_key") && f.read_string("provenance/run_key").rfind("agitated-bed run", 0) == 0;
  } catch (const std::exception&) {
    return false;
  }
}

// Whether a text file starts with `prefix` (a CSV header, an XML prolog).
inline bool text_starts_with(const std::string& path, const std::string& prefix) {
  std::ifstream in(path, std::ios::binary);
  std::string head(prefix.size(), '\0');
  return in.read(head.data(), std::streamsize(head.size())) && head == prefix;
}

// Whether another open file holds an exclusive lock on `path`: HDF5 locks a
// file it writes (flock) until it closes it, so a .part with a live writer
// (another case of a study sharing the folder) is told from a stale one.
// (Not when HDF5_USE_FILE_LOCKING=FALSE switches HDF5's locks off.)
inline bool locked_by_a_writer(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // (releases the lock if it was taken)
  return held;
}

// Creates and removes a file named after `stem` and this process, so that
// two processes checking the same folder at once never meet on one name.
// Returns errno of the failed create, 0 on success.
inline int probe_new_file(const std::string& stem) {
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    const std::string probe = stem + ".probe-" + std::to_string(::getpid()) + "-" + std::to_string(attempt);
    fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      ::unlink(probe.c_str());
      return 0;
    }
    if (errno != EEXIST) return errno;
  }
  return EEXIST;
}

// Whether two paths name one file: compared after resolving ".", ".." and
// symbolic links of the folders that exist ("./x.h5" and "x.h5" are one).
inline bool same_file_path(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  if (a.empty() || b.empty()) return false;  // (no path names no file)
  std::error_code ea, eb;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ea), ea), cb = fs::weakly_canonical(fs::absolute(b, eb), eb);
  if (ea || eb) return fs::absolute(a).lexically_normal() == fs::absolute(b).lexically_normal();
  return ca == cb;
}

// Refuses two of a run's files that name one file (each given as the flag
// that names it, e.g. "--output (its checkpoint)", and its path): one would
// overwrite or delete the other.
inline void check_distinct_files(const std::vector<std::pair<std::string, std::string>>& files) {
  for (std::size_t i = 0; i < files.size(); ++i)
    for (std::size_t j = i + 1; j < files.size(); ++j)
      if (!files[i].second.empty() && !files[j].second.empty() && same_file_path(files[i].second, files[j].second))
        throw UsageError(fmt::format("{} and {} name the same file, {}{}: one would overwrite the other; choose another path",
                                     files[i].first, files[j].first, files[i].second,
                                     files[i].second == files[j].second ? std::string() : " (" + files[j].second + ")"));
}

// Checks that `path` (given by `what`, e.g. "--output") can be written now:
// the folder exists and a file can be created in it (probed with a file of
// this process's own, created and removed); a stale path.part of an
// interrupted write is named in `notes` (the write replaces it), one that
// another process is writing is not; path is not a folder; an existing file
// at path is replaced only if `ours(path)` or `overwrite`. Throws IoError
// naming the flag, the path and the reason.
inline void check_output_path(const std::string& what, const std::string& path, const std::function<bool(const std::string&)>& ours,
                              bool overwrite, std::vector<std::string>* notes = nullptr) {
  namespace fs = std::filesystem;
  if (path.empty()) throw UsageError(what + ": an empty path is not a file name");
  const fs::path p(path);
  const fs::path folder = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw IoError(
        fmt::format("{} {}: the folder {} {}", what, path, folder.string(), fs::exists(folder, ec) ? "is not a folder" : "does not exist"));
  if (fs::is_directory(p, ec)) throw IoError(fmt::format("{} {}: is a folder, not a file name", what, path));
  if (fs::exists(p, ec) && !overwrite && !(ours && ours(path)))
    throw IoError(
        fmt::format("{} {}: the file exists and was not written by this program for this purpose; it is not overwritten "
                    "(move it, choose another path, or pass --overwrite)",
                    what, path));
  const std::string part = path + ".part";
  // A stale .part is not removed here (a check that then refuses the run
  // must leave every file as it was): the write replaces it.
  if (fs::exists(part, ec)) {
    if (fs::is_directory(part, ec)) throw IoError(fmt::format("{} {}: {} is a folder in the way of the temporary file", what, path, part));
    if (notes && !locked_by_a_writer(part))
      notes->push_back(fmt::format("{} (left by an interrupted write) is replaced when {} is written", part, path));
  }
  if (const int err = probe_new_file(path); err != 0)
    throw IoError(fmt::format("{} {}: cannot create a file in {}: {}", what, path, folder.string(), std::strerror(err)));
}

// Creates the folder `dir` (given by `what`) if needed and checks that it
// takes a new file.
inline void check_output_folder(const std::string& what, const std::string& dir) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw UsageError(what + ": an empty path is not a folder name");
  std::error_code made, ec;
  fs::create_directories(dir, made);
  if (!fs::is_directory(dir, ec))  // (the reason is the create's: a later call would overwrite it)
    throw IoError(
        fmt::format("{} {}: cannot create the folder{}", what, dir, made ? ": " + made.message() : std::string(" (a file is in the way)")));
  if (const int err = probe_new_file((fs::path(dir) / ".mixstress-write").string()); err != 0)
    throw IoError(fmt::format("{} {}: cannot create a file in it: {}", what, dir, std::strerror(err)));
}

// A folder of pictures (given by `what`): made when the pictures are drawn
// (a refused run leaves none), so checked now without making it: an
// existing one must take a new file and hold no PNG that is not ours
// (png_tag.hpp: a picture of the same name would replace it, and a folder
// of someone's pictures is not ours to fill); a missing one, its nearest
// existing folder must take the new folder.
inline void check_picture_folder(const std::string& what, const std::string& dir) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw UsageError(what + ": an empty path is not a folder name");
  std::error_code ec;
  const fs::path target = fs::absolute(dir, ec);
  fs::path at = target;
  while (!fs::exists(at, ec) && at.has_relative_path()) at = at.parent_path();
  if (!fs::is_directory(at, ec)) throw IoError(fmt::format("{} {}: cannot create the folder: {} is not a folder", what, dir, at.string()));
  if (const int err = probe_new_file((at / ".mixstress-write").string()); err != 0)
    throw IoError(fmt::format("{} {}: cannot create {} in {}: {}", what, dir, at == target ? "a file" : "the folder", at.string(),
                              std::strerror(err)));
  if (at != target) return;  // (a new folder holds nothing yet)
  const std::vector<std::string> foreign = foreign_pngs(dir);
  if (foreign.empty()) return;
  throw IoError(fmt::format("{} {}: {}{}: move it, or choose another folder", what, dir, picture_in_the_way(foreign[0]),
                            foreign.size() > 1 ? fmt::format("; and {} more such files", foreign.size() - 1) : std::string()));
}

}  // namespace mixstress
