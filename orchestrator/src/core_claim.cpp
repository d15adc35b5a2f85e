#include "core_claim.hpp"
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace hf::orch {

namespace {
// The lock file at `path`, created if missing. For writing where it may be (flock on NFS is a
// POSIX lock, which needs it), else read-only, which a local flock needs no more than: another
// user's file in a sticky /tmp may then be opened, though not written or created over.
int open_lock(const std::string& path) {
  for (const int mode : {O_RDWR, O_RDONLY}) {
    int fd = ::open(path.c_str(), mode | O_CLOEXEC);
    if (fd < 0 && errno == ENOENT) {
      fd = ::open(path.c_str(), mode | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
      if (fd >= 0)
        ::fchmod(fd, 0644); // whatever the umask: other users lock it too
      else if (errno == EEXIST)
        fd = ::open(path.c_str(), mode | O_CLOEXEC); // another run created it meanwhile
    }
    if (fd >= 0 || errno != EACCES) return fd;
  }
  return -1;
}
} // namespace

CoreClaim::~CoreClaim() {
  if (fd_ >= 0) ::close(fd_);
}

std::string CoreClaim::take(const std::vector<int>& cores, const std::string& dir) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  // In the cores' order, so that two runs starting together do not take one lock each and then
  // both give up.
  std::vector<int> order = cores;
  std::sort(order.begin(), order.end());
  std::vector<std::pair<int, int>> held; // core, descriptor
  std::string refused;
  for (const int c : order) {
    const std::string path = dir + "/hydrofrac-core-" + std::to_string(c) + ".lock";
    const int fd = open_lock(path);
    if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      held.emplace_back(c, fd);
      continue;
    }
    const int error = errno; // of the open or of the lock, whichever failed
    refused = error == EWOULDBLOCK ? "another run has pinned its own to these cores"
                                   : "cannot lock " + path + ": " + std::strerror(error);
    if (fd >= 0) ::close(fd);
    break;
  }
  // Only the messages' core stays claimed: the LBM's other threads may share a core with a run
  // that is left to the system.
  for (const auto& [c, fd] : held) {
    if (refused.empty() && c == cores.front())
      fd_ = fd;
    else
      ::close(fd);
  }
  return refused;
}

} // namespace hf::orch
