// Ctrl-C (SIGINT), SIGTERM as a batch system sends it before it kills a job, and SIGPIPE when
// the reader of the console output has gone (`orchestrator ... | head` killed the run, leaving no
// run.json), caught while an InterruptGuard lives: a run asks interrupted() between its steps and
// ends with a final output, so that nothing it wrote is lost. A second Ctrl-C or SIGTERM stops
// it at once.
#pragma once

namespace hf {

class InterruptGuard {
public:
  InterruptGuard();  // catches the three signals, the flag down
  ~InterruptGuard(); // gives them back to the handlers before
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  // Whether any of them came since the guard was made.
  static bool interrupted();

private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
  void (*previous_pipe_)(int);
};

} // namespace hf
