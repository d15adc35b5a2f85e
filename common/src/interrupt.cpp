#include "hf/interrupt.hpp"

#include <csignal>

namespace hf {

namespace {
volatile std::sig_atomic_t caught = 0;      // what a signal handler may write
volatile std::sig_atomic_t pipe_closed = 0; // SIGPIPE came: the console's reader has gone

// The first asks the run to end after its step at hand; a second Ctrl-C or SIGTERM, which a step
// or window that takes long may need, stops it at once (a closed pipe stays closed: ignored).
extern "C" void on_signal(int sig) {
  caught = 1;
  if (sig == SIGPIPE) pipe_closed = 1;
  std::signal(sig, sig == SIGPIPE ? SIG_IGN : SIG_DFL);
}
} // namespace

InterruptGuard::InterruptGuard() {
  caught = 0;
  pipe_closed = 0;
  previous_int_ = std::signal(SIGINT, on_signal);
  previous_term_ = std::signal(SIGTERM, on_signal);
  previous_pipe_ = std::signal(SIGPIPE, on_signal);
}

InterruptGuard::~InterruptGuard() {
  std::signal(SIGINT, previous_int_);
  std::signal(SIGTERM, previous_term_);
  // Given back its default, SIGPIPE would kill the program at its next write, the flush of the
  // console's last lines at exit included, after its final output: exit 141 instead of 0.
  if (!pipe_closed) std::signal(SIGPIPE, previous_pipe_);
}

bool InterruptGuard::interrupted() {
  return caught != 0;
}

} // namespace hf
