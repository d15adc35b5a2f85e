// Ctrl-C (SIGINT), and SIGTERM as a batch system sends it before it kills a job, caught while an
// InterruptGuard lives: a run asks interrupted() between its steps and ends with a final output,
// so that nothing it wrote is lost.
#pragma once

namespace hf {

class InterruptGuard {
public:
  InterruptGuard();  // catches both signals, the flag down
  ~InterruptGuard(); // gives them back to the handlers before
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  // Whether either signal came since the guard was made.
  static bool interrupted();

private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

} // namespace hf
