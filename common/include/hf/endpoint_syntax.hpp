// What a coupling endpoint may be: ipc://PATH, or tcp://HOST:PORT with a port of 1 to 65535 (or 0
// or *, any free port, where the orchestrator binds). ZeroMQ takes more (inproc://, a port past
// 65535 that it maps to another), and a solver given one waited its whole deadline for nobody.
#pragma once
#include <string>

namespace hf {

// Empty if `endpoint` is one the run can use (`bind`: the orchestrator's own), else why not.
std::string endpoint_fault(const std::string& endpoint, bool bind);

} // namespace hf
