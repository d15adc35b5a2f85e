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

struct PlacementRequest {
  std::vector<int> cores;    // those the orchestrator may use, the one for the messages first
  bool wanted = true;        // [coupling] pin
  bool serial = true;        // the scheme
  bool launches = true;      // false with --attach (started elsewhere) or --check (no windows)
  std::string user_binding;  // an OpenMP binding variable set in the environment, which rules
  bool user_wait_policy = false; // OMP_WAIT_POLICY set in the environment, which rules
  std::string claim_refused;     // why the messages' core could not be claimed (CoreClaim)
};

struct Placement {
  int message_core = -1;            // the orchestrator's and the DEM's core; -1: not pinned
  std::vector<int> lbm;             // the LBM's cores, that one first, then in their order
  std::vector<std::string> dem_env; // what each solver's environment gains ("NAME=value"): the
  std::vector<std::string> lbm_env; // wait policy, and a pinned LBM's places
  std::string note;                 // for the log: where they went, or why nothing was pinned
};

Placement plan_placement(const PlacementRequest& r);

// The cores the calling thread may run on (empty if they cannot be read).
std::vector<int> allowed_cpus();
// The first OpenMP binding variable set in the environment, or an empty string.
std::string openmp_binding_in_environment();
// Binds the calling thread, the orchestrator's, to `core`; throws RunError if the system refuses.
void bind_orchestrator(int core);

} // namespace hf::orch
