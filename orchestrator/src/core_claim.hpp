// The core a run pins its messages to, claimed by a lock on DIR/hydrofrac-core-N.lock that lasts
// as long as the object (the system drops it with the process, however that ends). Runs that
// share cores do better left to the system: two borehole_small runs started together took 10.7 s
// each pinned to the same core, and within minutes 8.9–9.3 s each pinned to a core each against
// 7.0–7.1 s each with neither pinned.
#pragma once
#include <string>
#include <vector>

namespace hf::orch {

class CoreClaim {
public:
  CoreClaim() = default;
  CoreClaim(const CoreClaim&) = delete;
  CoreClaim& operator=(const CoreClaim&) = delete;
  ~CoreClaim();
  // Claims cores.front() if no other run holds any of `cores`, and returns an empty string;
  // otherwise why not ("another run has pinned its own to these cores", or the lock that could
  // not be taken and the system's reason). A claim held before is let go first.
  std::string take(const std::vector<int>& cores, const std::string& dir);

private:
  int fd_ = -1;
};

} // namespace hf::orch
