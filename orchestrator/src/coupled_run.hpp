// The coupled loop (PROTOCOL.md section 7): handshake, sub-cycling, windows in the serial or
// parallel scheme, scheduled output, progress, faults, and the run summary.
#pragma once
#include "coupling_config.hpp"
#include "hf/case_file.hpp"
#include "subcycling.hpp"
#include <map>
#include <string>

namespace hf::orch {

struct RunOptions {
  bool check = false;  // stop after the handshake and print the derived quantities
  bool attach = false; // wait for solvers started elsewhere
};

// Runs the case; returns the exit code (0 done or interrupted cleanly, 1 run-time failure,
// 2 bad case or protocol version mismatch).
int run_coupled(const CaseFile& c, const CouplingConfig& cfg, const RunOptions& options);

} // namespace hf::orch
