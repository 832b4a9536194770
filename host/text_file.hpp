#pragma once
// A small text output (CSV table, report page) written whole or not at all:
// into PATH.part, then renamed over PATH, so an interrupted run leaves no
// half-written table. The .part is held under an exclusive lock (flock)
// from its creation to its rename, so two processes writing one table (the
// cases of a study sharing its folder) take turns instead of writing into one
// .part at once, and a start-up check tells a live .part from a stale one.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "errors.hpp"
#include "file_lock.hpp"

namespace mixstress {

namespace detail {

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
