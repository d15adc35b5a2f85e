#include "placement.hpp"
#include "hf/errors.hpp"
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <sched.h>
#include <sstream>
#include <sys/file.h>
#include <thread>
#include <unistd.h>

namespace hf::orch {

namespace {
std::string core_list(const std::vector<int>& cpus, std::size_t from) {
  std::string s;
  for (std::size_t i = from; i < cpus.size(); ++i)
    s += (i > from ? (i + 1 == cpus.size() ? " and " : ", ") : "") + std::to_string(cpus[i]);
  return s;
}
} // namespace

Placement plan_placement(const std::vector<int>& cores, bool wanted, bool serial, bool attach,
                         const std::string& user_binding) {
  Placement p;
  if (attach) return p; // the solvers run elsewhere: nothing to place
  const char* why = nullptr;
  if (!wanted)
    why = "[coupling] pin = false";
  else if (!serial)
    why = "the parallel scheme computes both solvers at once";
  else if (cores.size() < 2)
    why = "one core";
  if (why) {
    p.note = std::string("orchestrator: processes not pinned (") + why + ")";
    return p;
  }
  if (!user_binding.empty()) {
    p.note = "orchestrator: processes not pinned (" + user_binding + " is set)";
    return p;
  }
  p.messages = {cores.front()};
  p.lbm = cores;
  std::string places;
  for (const int c : cores) places += (places.empty() ? "{" : ",{") + std::to_string(c) + "}";
  p.lbm_env = {"OMP_PLACES=" + places, "OMP_PROC_BIND=close"};
  p.note = "orchestrator: the orchestrator, the DEM and the LBM's first thread on core " +
           std::to_string(cores.front()) + ", the LBM's other threads on " +
           (cores.size() > 2 ? "cores " : "core ") + core_list(cores, 1) +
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

namespace {
// Busy and total time of every core so far, in /proc/stat's ticks.
std::map<int, std::pair<long long, long long>> core_ticks() {
  std::map<int, std::pair<long long, long long>> ticks;
  std::ifstream f("/proc/stat");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("cpu", 0) != 0 || line.size() < 4 || line[3] < '0' || line[3] > '9') continue;
    std::istringstream in(line.substr(3));
    int core;
    long long user, nice, system, idle, iowait = 0, irq = 0, softirq = 0, steal = 0;
    if (!(in >> core >> user >> nice >> system >> idle)) continue;
    in >> iowait >> irq >> softirq >> steal;
    const long long busy = user + nice + system + irq + softirq + steal;
    ticks[core] = {busy, busy + idle + iowait};
  }
  return ticks;
}
} // namespace

std::vector<int> least_busy_first(std::vector<int> cores, double seconds) {
  const auto before = core_ticks();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const auto after = core_ticks();
  auto load = [&](int c) {
    const auto a = before.find(c), b = after.find(c);
    if (a == before.end() || b == after.end()) return 0.0;
    const long long total = b->second.second - a->second.second;
    return total > 0 ? double(b->second.first - a->second.first) / double(total) : 0.0;
  };
  std::vector<std::pair<double, int>> ranked;
  for (const int c : cores) ranked.emplace_back(load(c), c);
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  for (std::size_t i = 0; i < cores.size(); ++i) cores[i] = ranked[i].second;
  return cores;
}

CoreClaim::~CoreClaim() {
  if (fd_ >= 0) ::close(fd_);
}

bool CoreClaim::take(const std::vector<int>& cores, const std::string& dir) {
  std::vector<int> held;
  bool free = true;
  for (const int c : cores) {
    const std::string path = dir + "/hydrofrac-core-" + std::to_string(c) + ".lock";
    // Read-only, which flock needs no more than, so that other users' runs may lock the same file;
    // close-on-exec, so that the solvers do not hold the lock after the orchestrator has gone.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0 || ::flock(fd, LOCK_EX | LOCK_NB) != 0) { // held, or not to be opened
      if (fd >= 0) ::close(fd);
      free = false;
      break;
    }
    held.push_back(fd);
  }
  // Only the messages' core stays taken: the LBM's other threads may share a core with a run
  // that is left to the system.
  for (std::size_t i = free ? 1 : 0; i < held.size(); ++i) ::close(held[i]);
  if (free && !held.empty()) fd_ = held.front();
  return free && !held.empty();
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
