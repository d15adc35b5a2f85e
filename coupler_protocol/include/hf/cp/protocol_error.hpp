// Errors of the coupling protocol: they name the peer, the message and what was wrong.
#pragma once
#include "hf/errors.hpp"
#include <string>

namespace hf::cp {

struct ProtocolError : hf::RunError {
  using hf::RunError::RunError;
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
