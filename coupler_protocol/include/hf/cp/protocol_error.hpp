// Errors of the coupling protocol: they name the peer, the message and what was wrong.
#pragma once
#include "hf/errors.hpp"
#include <string>

namespace hf::cp {

struct ProtocolError : hf::RunError {
  using hf::RunError::RunError;
  // Who sent the message that was wrong, where the receiver knows (the orchestrator's endpoint
  // hears both solvers: the one it waits for may not be the one at fault).
  std::string peer;
};

// A wait that passed its deadline.
struct TimeoutError : ProtocolError {
  using ProtocolError::ProtocolError;
};

// The peer speaks another major version: refused before any step (exit code 2).
struct VersionError : ProtocolError {
  using ProtocolError::ProtocolError;
};

} // namespace hf::cp
