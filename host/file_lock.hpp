#pragma once
// Exclusive locks (flock) on named files: a text table's .part held from its
// creation to its rename (text_file.hpp), and a run's claim on its output
// (RunOutputLock), so two processes never write one file at once.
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

inline constexpr int kLockHeldElsewhere = -2;

// Opens path for writing under an exclusive lock. Retries if path was renamed
// or removed (by the process that held the lock) while this one waited for
// it, so the lock held is on the file now named path. On a file system
// without locks (flock fails other than by a signal or a holder) it goes on
// unlocked, as before. wait = false: kLockHeldElsewhere at once if another
// open file holds the lock. -1 if path cannot be opened (errno says why).
inline int open_locked(const std::string& path, bool wait = true) {
  for (;;) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return -1;
    int locked;
    while ((locked = ::flock(fd, wait ? LOCK_EX : LOCK_EX | LOCK_NB)) != 0 && errno == EINTR) {
    }
    if (locked != 0 && errno == EWOULDBLOCK && !wait) {
      ::close(fd);
      return kLockHeldElsewhere;
    }
    if (locked != 0) return fd;
    struct stat held = {}, named = {};
    if (::fstat(fd, &held) == 0 && ::stat(path.c_str(), &named) == 0 && held.st_ino == named.st_ino && held.st_dev == named.st_dev)
      return fd;
    ::close(fd);
  }
}

}  // namespace detail

// A run's claim on its output file, held from its checks to its end: a
// second run started on the same output (another shell, another worker of
// a study) is refused by name instead of replacing the first one's
// checkpoint or removing it at its end. The claim is the empty file
// `<output>.lock`, locked while the run lives and removed when it ends (a
// stale one, of a run that was killed, is taken over).
class RunOutputLock {
 public:
  // Throws IoError naming `what` (the flag) if another process holds the
  // claim, or if a file that is not ours is in the way of the lock file.
  RunOutputLock(const std::string& what, const std::string& output) : path_(output + ".lock") {
    struct stat st = {};  // (lstat: a symbolic link is not our lock file either)
    if (::lstat(path_.c_str(), &st) == 0 && (!S_ISREG(st.st_mode) || st.st_size != 0))
      throw IoError(what + " " + output + ": " + path_ + " is in the way (not an empty lock file of a run; it is not overwritten)");
    fd_ = detail::open_locked(path_, false);
    if (fd_ == detail::kLockHeldElsewhere)
      throw IoError(what + " " + output + ": another run is writing it now (it holds " + path_ +
                    "); wait for it to end, or choose another output");
    if (fd_ < 0) throw IoError(what + " " + output + ": cannot create " + path_ + ": " + std::strerror(errno));
  }
  RunOutputLock(const RunOutputLock&) = delete;
  RunOutputLock& operator=(const RunOutputLock&) = delete;
  // Removed while still locked: a process waiting on this inode then finds
  // it no longer named path and opens the new one (open_locked's retry).
  ~RunOutputLock() {
    ::unlink(path_.c_str());
    ::close(fd_);
  }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace mixstress
