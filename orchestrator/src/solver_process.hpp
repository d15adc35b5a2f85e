// A solver launched as a child of the orchestrator: its output is forwarded line by line with its
// role as prefix, and its death is seen at once (PROTOCOL.md section 9).
#pragma once
#include <string>
#include <sys/types.h>
#include <thread>
#include <vector>

namespace hf::orch {

class SolverProcess {
public:
  // Starts `command` (argv) for `role`, with `env` ("NAME=value") added to the environment and,
  // unless `cpus` is empty, on those cores. Throws UsageError if it cannot be started, RunError
  // if it cannot be bound to `cpus` or forked.
  SolverProcess(std::string role, const std::vector<std::string>& command,
                const std::vector<std::string>& env = {}, const std::vector<int>& cpus = {});
  ~SolverProcess();
  SolverProcess(const SolverProcess&) = delete;
  SolverProcess& operator=(const SolverProcess&) = delete;

  // Throws RunError naming the role if the process has ended ("exited with code 3", "killed by
  // signal 9").
  void check_alive();
  // Ended with exit code 0 (known once check_alive or wait_or_kill has seen it end).
  bool exited_cleanly() const;
  // Waits up to `seconds` for the process to end, then kills it. Returns its exit status text.
  std::string wait_or_kill(double seconds);
  pid_t pid() const { return pid_; }
  const std::string& role() const { return role_; }

private:
  std::string role_;
  pid_t pid_ = -1;
  bool ended_ = false;
  int status_ = 0;
  std::vector<std::thread> forwarders_;
};

// How a wait status reads: "exited with code 1", "killed by signal 9 (Killed)".
std::string describe_status(int status);

} // namespace hf::orch
