#include "placement.hpp"
#include "hf/errors.hpp"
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

Placement plan_placement(const std::vector<int>& allowed, bool wanted, bool serial, bool attach,
                         const std::string& user_binding) {
  Placement p;
  if (attach) return p; // the solvers run elsewhere: nothing to place
  const char* why = nullptr;
  if (!wanted)
    why = "[coupling] pin = false";
  else if (!serial)
    why = "the parallel scheme computes both solvers at once";
  else if (allowed.size() < 2)
    why = "one core";
  if (why) {
    p.note = std::string("orchestrator: processes not pinned (") + why + ")";
    return p;
  }
  if (!user_binding.empty()) {
    p.note = "orchestrator: processes not pinned (" + user_binding + " is set)";
    return p;
  }
  p.messages = {allowed.front()};
  p.lbm = allowed;
  std::string places;
  for (const int c : allowed) places += (places.empty() ? "{" : ",{") + std::to_string(c) + "}";
  p.lbm_env = {"OMP_PLACES=" + places, "OMP_PROC_BIND=close"};
  p.note = "orchestrator: the orchestrator, the DEM and the LBM's first thread on core " +
           std::to_string(allowed.front()) + ", the LBM's other threads on " +
           (allowed.size() > 2 ? "cores " : "core ") + core_list(allowed, 1) +
           " ([coupling] pin = false leaves them to the system)";
  return p;
}

std::vector<int> allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

std::string openmp_binding_in_environment() {
  for (const char* name : {"OMP_PLACES", "OMP_PROC_BIND", "GOMP_CPU_AFFINITY"})
    if (std::getenv(name)) return name;
  return "";
}

void bind_thread(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int c : cpus) CPU_SET(c, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0)
    throw RunError("cannot bind to core(s) " + core_list(cpus, 0) + ": " + std::strerror(errno) +
                   "; [coupling] pin = false leaves the processes to the system");
}

} // namespace hf::orch
