#include "core_load.hpp"
#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace hf::orch {

std::map<int, CoreTicks> read_core_ticks(std::istream& stat) {
  std::map<int, CoreTicks> ticks;
  for (std::string line; std::getline(stat, line);) {
    // "cpu " is the sum over all cores.
    if (line.rfind("cpu", 0) != 0 || line.size() < 4 || line[3] < '0' || line[3] > '9') continue;
    std::istringstream in(line.substr(3));
    int core;
    long long user, nice, system, idle, iowait = 0, irq = 0, softirq = 0, steal = 0;
    if (!(in >> core >> user >> nice >> system >> idle)) continue;
    in >> iowait >> irq >> softirq >> steal; // missing on old kernels: zero
    const long long busy = user + nice + system + irq + softirq + steal;
    ticks[core] = {busy, busy + idle + iowait};
  }
  return ticks;
}

std::vector<int> least_busy_first(std::vector<int> cores, const std::map<int, CoreTicks>& before,
                                  const std::map<int, CoreTicks>& after) {
  auto load = [&](int c) {
    const auto a = before.find(c), b = after.find(c);
    if (a == before.end() || b == after.end()) return 0.0;
    const long long total = b->second.total - a->second.total;
    return total > 0 ? double(b->second.busy - a->second.busy) / double(total) : 0.0;
  };
  std::stable_sort(cores.begin(), cores.end(), [&](int x, int y) { return load(x) < load(y); });
  return cores;
}

std::vector<int> least_busy_first(std::vector<int> cores, double seconds) {
  auto sample = [] {
    std::ifstream f("/proc/stat");
    return read_core_ticks(f);
  };
  const auto before = sample();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  return least_busy_first(std::move(cores), before, sample());
}

} // namespace hf::orch
