// The solver side of a whole run (PROTOCOL.md section 7): a solver implements Participant and
// run_participant() drives it through HELLO, CONFIG, STATIC, the windows, OUTPUT and FINISH,
// refuses CHECKPOINT, and turns every failure into an ERROR message and an exit code.
#pragma once
#include "hf/cp/endpoint.hpp"
#include "hf/cp/typed.hpp"
#include <string>
#include <vector>

namespace hf::cp {

// The case as CONFIG stage=case carries it.
struct CaseText {
  std::string text, name, run_dir;
  std::vector<std::string> overrides; // "section.key=value", applied over the text
};

class Participant {
public:
  virtual ~Participant() = default;
  // CONFIG stage=case: read and validate the case; put "dt" (LBM) or "dt_stable" (DEM) and any
  // "derived.NAME" into `reply`. Throw hf::UsageError for a bad case.
  virtual void configure(const CaseText& c, Message& reply) = 0;
  // CONFIG stage=steps: the step the orchestrator imposes, and the run's length.
  virtual void set_steps(double dt, std::int64_t steps_per_window, std::int64_t windows,
                         double t0) = 0;
  // Whether this participant owns the particle set (the DEM) and sends STATIC after CONFIG.
  virtual bool owns_particles() const = 0;
  virtual ParticleSet particles() { return {}; }
  virtual void receive_particles(const ParticleSet&) {}
  // STEP: advance one window; return the RESULT (the loop adds "compute_s").
  virtual Message step(const Message& step) = 0;
  // OUTPUT: write this instant; return its XDMF grid (paths relative to the run folder) or "".
  virtual std::string output(std::uint64_t window, double t, std::int64_t index) = 0;
  // The run ends (FINISH, an error, or a silent orchestrator): close every output file.
  virtual void finish(const std::string& reason) = 0;
};

// Returns the exit code: 0 after FINISH, 1 on a run-time failure, 2 for a bad case or version.
int run_participant(Participant& participant, const Hello& hello, const std::string& endpoint);

} // namespace hf::cp
