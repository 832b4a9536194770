#pragma once
// A small text output (CSV table, report page) written whole or not at all:
// into PATH.part, then renamed over PATH, so an interrupted run leaves no
// half-written table. The .part is held under an exclusive lock (flock)
// from its creation to its rename, so two processes writing one table (the
// cases of a study sharing its folder) take turns instead of writing into one
// .part at once, and a start-up check tells a live .part from a stale one.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "errors.hpp"

namespace mixstress {

namespace detail {

// Opens path for writing under an exclusive lock. Retries if path was renamed
// away (by the writer that held the lock) while this one waited for it, so
// the lock held is on the file now named path. On a file system without
// locks (flock fails other than by a signal) it writes unlocked, as before.
inline int open_locked(const std::string& path) {
  for (;;) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return -1;
    int locked;
    while ((locked = ::flock(fd, LOCK_EX)) != 0 && errno == EINTR) {
    }
    if (locked != 0) return fd;
    struct stat held = {}, named = {};
    if (::fstat(fd, &held) == 0 && ::stat(path.c_str(), &named) == 0 && held.st_ino == named.st_ino && held.st_dev == named.st_dev)
      return fd;
    ::close(fd);
  }
}

inline bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += std::size_t(n);
  }
  return true;
}

}  // namespace detail

inline void write_text_file(const std::string& path, const std::string& text) {
  const std::string part = path + ".part";
  const int fd = detail::open_locked(part);
  if (fd < 0) throw InputError("cannot write " + path + " (through " + part + "): " + std::strerror(errno));
  if (::ftruncate(fd, 0) != 0 || !detail::write_all(fd, text)) {
    const int err = errno;
    ::unlink(part.c_str());
    ::close(fd);
    throw InputError("cannot write " + path + " (through " + part + "): " + std::strerror(err));
  }
  // Renamed before the lock is released (by the close), so a writer waiting
  // for the lock finds the .part gone and starts a new one.
  if (::rename(part.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(part.c_str());
    ::close(fd);
    throw InputError("cannot write " + path + " (renaming " + part + "): " + std::strerror(err));
  }
  ::close(fd);
}

}  // namespace mixstress
