#include "placement.hpp"
#include "hf/errors.hpp"
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sched.h>

namespace hf::orch {

namespace {
std::string core_list(const std::vector<int>& cpus, std::size_t from) {
  std::string s;
  for (std::size_t i = from; i < cpus.size(); ++i)
    s += (i > from ? (i + 1 == cpus.size() ? " and " : ", ") : "") + std::to_string(cpus[i]);
  return s;
}
} // namespace

Placement plan_placement(const PlacementRequest& r) {
  Placement p;
  // Each solver waits while the other computes: OpenMP workers that spin between parallel regions
  // would take the cores the other solver needs (borehole_paper with closed pores, two LBM
  // threads, unpinned: 68.6 s spinning, 54.8 s passive), and a pinned LBM's workers, which cannot
  // move, would spin against whatever else the machine runs: borehole_small pinned beside two
  // busy loops, a window loop of 42.0 s with OpenMP's default wait against 14.8 s passive (16.6 s
  // unpinned), while on a quiet machine the default wait gained about a tenth (4.84-5.40 s against
  // 5.46-5.66 s).
  if (!r.user_wait_policy) p.dem_env = p.lbm_env = {"OMP_WAIT_POLICY=passive"};
  if (!r.launches) return p;
  std::string why;
  if (!r.wanted)
    why = "[coupling] pin = false";
  else if (!r.serial)
    why = "the parallel scheme computes both solvers at once";
  else if (r.cores.empty())
    why = "the cores this process may use could not be read";
  else if (r.cores.size() == 1)
    why = "one core";
  else if (!r.user_binding.empty())
    why = r.user_binding + " is set";
  else
    why = r.claim_refused;
  if (!why.empty()) {
    p.note = "orchestrator: processes not pinned (" + why + ")";
    return p;
  }
  p.message_core = r.cores.front();
  // The others in their own order: OMP_PROC_BIND=close fills them in turn, and numbering keeps
  // the neighbours the system gave them (on a machine with SMT, siblings are numbered apart).
  p.lbm = r.cores;
  std::sort(p.lbm.begin() + 1, p.lbm.end());
  std::string places;
  for (const int c : p.lbm) places += (places.empty() ? "{" : ",{") + std::to_string(c) + "}";
  p.lbm_env.push_back("OMP_PLACES=" + places);
  p.lbm_env.push_back("OMP_PROC_BIND=close");
  p.note = "orchestrator: the orchestrator, the DEM and the LBM's first thread on core " +
           std::to_string(p.message_core) + ", the LBM's other threads on " +
           (p.lbm.size() > 2 ? "cores " : "core ") + core_list(p.lbm, 1) +
           " ([coupling] pin = false leaves them to the system)";
  return p;
}

std::vector<int> allowed_cpus() {
  // A cpu_set_t holds CPU_SETSIZE (1024) cores; on a machine with more the call fails, and
  // nothing is pinned.
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

std::string openmp_binding_in_environment() {
  for (const char* name : {"OMP_PLACES", "OMP_PROC_BIND", "GOMP_CPU_AFFINITY", "KMP_AFFINITY"})
    if (std::getenv(name)) return name;
  return "";
}

void bind_orchestrator(int core) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(core, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) {
    const int error = errno;
    throw RunError("cannot bind the orchestrator to core " + std::to_string(core) + ": " +
                   std::strerror(error) + "; [coupling] pin = false leaves it to the system");
  }
}

} // namespace hf::orch
