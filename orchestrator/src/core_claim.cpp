#include "core_claim.hpp"
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace hf::orch {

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
    // Read-only, which flock needs no more than, and created only if missing: in a sticky /tmp
    // another user's file may be opened, not created over. Close-on-exec, so that the solvers do
    // not hold the lock once the orchestrator has gone.
    int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 && errno == ENOENT) {
      fd = ::open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
      if (fd >= 0) ::fchmod(fd, 0644); // whatever the umask: other users lock it too
    }
    if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      held.emplace_back(c, fd);
      continue;
    }
    refused = fd >= 0 && errno == EWOULDBLOCK ? "another run has pinned its own to these cores"
                                              : "cannot lock " + path + ": " + std::strerror(errno);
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
