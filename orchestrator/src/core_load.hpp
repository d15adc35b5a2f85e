// How busy each core has been, from /proc/stat, so that a run's messages go to a core that no
// other program keeps busy.
#pragma once
#include <istream>
#include <map>
#include <vector>

namespace hf::orch {

struct CoreTicks {
  long long busy = 0, total = 0;
};

// The per-core lines ("cpuN user nice system idle iowait irq softirq steal ...") of a /proc/stat;
// guest time is already in user and nice.
std::map<int, CoreTicks> read_core_ticks(std::istream& stat);
// `cores`, the least busy from `before` to `after` first, ties in their order; a core missing
// from either counts as idle.
std::vector<int> least_busy_first(std::vector<int> cores, const std::map<int, CoreTicks>& before,
                                  const std::map<int, CoreTicks>& after);
// The same over the next `seconds` of this machine (unchanged where /proc/stat cannot be read).
std::vector<int> least_busy_first(std::vector<int> cores, double seconds);

} // namespace hf::orch
