// Where the processes of a coupled run go on the cores. In the serial scheme the solvers take
// turns, and every window hands messages from the orchestrator to a solver and back, each through
// the ZeroMQ I/O threads of both ends: a hand-over from one core to another has to wake the other
// core. On the reference machine (two cores of a VM) a bare ZeroMQ round trip of borehole_small's
// kinematics took 172 us between cores and 44 us on one (`protocol_bench --particles 1267`, then
// under `taskset -c 0`). So the orchestrator, the DEM and the LBM's first OpenMP thread, with the
// I/O threads they start, share one core, and the LBM's other threads take the others.
#pragma once
#include <string>
#include <vector>

namespace hf::orch {

struct Placement {
  std::vector<int> messages;        // the core of the orchestrator and the DEM; empty: not pinned
  std::vector<int> lbm;             // the LBM's cores, that one first
  std::vector<std::string> lbm_env; // the LBM's OpenMP places, its first thread on that core
  std::string note;                 // for the log: where they went, or why nothing was pinned
};

// `cores`: the cores the orchestrator may run on, the one for the messages first; `wanted`:
// [coupling] pin; `serial`: the scheme; `attach`: the solvers are started elsewhere;
// `user_binding`: the name of an OpenMP binding variable set in the environment (empty if none),
// which is left to rule.
Placement plan_placement(const std::vector<int>& cores, bool wanted, bool serial, bool attach,
                         const std::string& user_binding);

// The cores the calling thread may run on.
std::vector<int> allowed_cpus();
// `cores`, the least busy over the next `seconds` first (as /proc/stat counts; ties and a system
// without it keep the order), so that the messages' core is not one another program keeps busy.
std::vector<int> least_busy_first(std::vector<int> cores, double seconds);
// The cores of a run that pins its processes: a lock on `dir`/hydrofrac-core-N.lock for the core
// of its messages, held while the object lives (the system drops it with the process, however
// that ends).
class CoreClaim {
public:
  CoreClaim() = default;
  CoreClaim(const CoreClaim&) = delete;
  CoreClaim& operator=(const CoreClaim&) = delete;
  ~CoreClaim();
  // Takes cores.front() if no other run holds any of `cores`. Runs that share cores are better
  // left to the system: two borehole_small runs started together took 10.7 s each pinned to the
  // same core, and within minutes 8.9–9.3 s each pinned to a core each against 7.0–7.1 s each
  // with neither pinned; with this claim (the first pinned, the second not) 8.1–10.4 s against
  // 8.3–9.3 s with neither, later on a slower machine.
  bool take(const std::vector<int>& cores, const std::string& dir);

private:
  int fd_ = -1;
};

// The first OpenMP binding variable set in the environment, or an empty string.
std::string openmp_binding_in_environment();
// Binds the calling thread to `cpus`; throws RunError if the system refuses.
void bind_thread(const std::vector<int>& cpus);

} // namespace hf::orch
