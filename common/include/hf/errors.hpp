// Error kinds shared by every executable: each maps to one exit code (the README, Running).
#pragma once
#include <stdexcept>
#include <string>

namespace hf {

// Bad usage or a bad case: the input is wrong, nothing ran. Exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A failure while running: instability, a dead peer, an I/O error. Exit code 1.
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

} // namespace hf
