#include "hf/cp/participant.hpp"
#include "hf/cp/protocol_error.hpp"
#include "hf/errors.hpp"
#include <chrono>
#include <cmath>
#include <iostream>

namespace hf::cp {
namespace {

using Clock = std::chrono::steady_clock;

// Until CONFIG says otherwise, how long a solver waits for the orchestrator.
constexpr double kDefaultDeadlineS = 120;

Message reply_to(MessageType type, std::uint64_t window = 0) {
  return make_message(type, true, window);
}

// An ERROR carrying `kind` (usage or run), so the orchestrator can pick its exit code.
Message error_message(const std::string& reason, const std::string& kind) {
  Message m = make_error(reason);
  m.set("kind", kind);
  return m;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t end = s.find('\n', pos);
    if (end == std::string::npos) end = s.size();
    if (end > pos) out.push_back(s.substr(pos, end - pos));
    pos = end + 1;
  }
  return out;
}

} // namespace

int run_participant(Participant& p, const Hello& hello, const std::string& endpoint) {
  const std::string me = hello.role + " participant";
  SolverEndpoint ep(endpoint, hello.role);
  Millis deadline(std::int64_t(kDefaultDeadlineS * 1000));
  // PROTOCOL.md section 7: hello sent -> greeted (HELLO|REPLY) -> configured (CONFIG case) ->
  // started (CONFIG steps) -> ready (STATIC exchanged, windows may run).
  enum class State { HelloSent, Greeted, Configured, Started, Ready } state = State::HelloSent;
  const char* const state_names[] = {"hello sent", "greeted", "configured", "started", "ready"};
  auto unexpected = [&](const Message& m, const std::string& why = "") {
    return ProtocolError("unexpected " + m.label() + " in state " + state_names[int(state)] + why);
  };
  auto require = [&](State s, const Message& m) {
    if (state != s)
      throw unexpected(m, std::string(" (it belongs in state ") + state_names[int(s)] + ")");
  };
  bool started = false;
  std::int64_t windows = 0;      // from CONFIG steps
  std::uint64_t next_window = 0; // the STEP due: windows come 0, 1, ... (PROTOCOL.md section 7)
  // Reports the failure to the orchestrator and closes the output; finish() must not throw here.
  auto fail = [&](const std::string& reason, const std::string& kind, int code) {
    std::cerr << me << ": " << reason << "\n";
    try {
      ep.send(error_message(reason, kind), Millis(1000));
    } catch (const std::exception&) {
    }
    try {
      if (started) p.finish("abort");
    } catch (const std::exception& e) {
      std::cerr << me << ": while closing the output: " << e.what() << "\n";
    }
    return code;
  };
  try {
    ep.send(to_message(hello));
    for (;;) {
      Message m = ep.receive(deadline);
      // The orchestrator answers HELLO and asks everything else (section 6).
      if (m.is_reply() != (m.type == MessageType::Hello)) throw unexpected(m);
      switch (m.type) {
      case MessageType::Hello:
        require(State::HelloSent, m);
        m.text("name");
        m.text("version");
        state = State::Greeted;
        break;
      case MessageType::Config: {
        Message r = reply_to(MessageType::Config);
        const std::string stage = m.text("stage");
        if (stage == "case") {
          require(State::Greeted, m);
          if (m.meta.count("solver_deadline")) {
            const double s = m.number("solver_deadline");
            // Counted in whole milliseconds: below one it came out as 0 ms, no wait at all.
            if (!(s >= 1e-3 && s <= 1e6))
              throw ProtocolError("CONFIG: solver_deadline = " + m.text("solver_deadline") +
                                  " is not a number of seconds in [0.001, 1e6]");
            deadline = Millis(std::int64_t(std::ceil(s * 1000)));
          }
          CaseText c{m.text("case"), m.text("case_name"), m.text("run_dir"), {}};
          if (m.meta.count("overrides")) c.overrides = split_lines(m.meta.at("overrides"));
          p.configure(c, r);
          state = State::Configured;
          r.set("stage", "case");
          ep.send(std::move(r));
        } else if (stage == "steps") {
          require(State::Configured, m);
          const double dt = m.number("dt"), t0 = m.number("t0");
          const std::int64_t per_window = m.integer("steps_per_window");
          windows = m.integer("windows");
          if (!(std::isfinite(dt) && dt > 0))
            throw ProtocolError("CONFIG steps: dt = " + m.text("dt") + " is not a positive step");
          if (per_window < 1 || windows < 1)
            throw ProtocolError("CONFIG steps: steps_per_window = " + m.text("steps_per_window") +
                                " and windows = " + m.text("windows") + " must both be at least 1");
          if (!std::isfinite(t0))
            throw ProtocolError("CONFIG steps: t0 = " + m.text("t0") + " is not a time");
          p.set_steps(dt, per_window, windows, t0);
          started = true;
          state = State::Started;
          r.set("stage", "steps");
          ep.send(std::move(r));
          if (p.owns_particles()) {
            ep.send(to_message(p.particles(), "initial"));
            state = State::Ready;
          }
        } else {
          throw ProtocolError("CONFIG stage '" + stage + "' is neither case nor steps");
        }
        break;
      }
      case MessageType::Static:
        if (p.owns_particles()) throw unexpected(m, " (this participant owns the particles)");
        require(State::Started, m);
        m.text("reason");
        p.receive_particles(particle_set_from(m));
        state = State::Ready;
        ep.send(reply_to(MessageType::Static));
        break;
      case MessageType::Step: {
        require(State::Ready, m);
        if (m.window != next_window || std::int64_t(m.window) >= windows)
          throw ProtocolError("STEP for window " + std::to_string(m.window) + " where window " +
                              std::to_string(next_window) + " of " + std::to_string(windows) +
                              " is due");
        m.number("t");
        ++next_window;
        const auto t0 = Clock::now();
        Message r = p.step(m);
        r.set("compute_s", std::chrono::duration<double>(Clock::now() - t0).count());
        ep.send(std::move(r));
        break;
      }
      case MessageType::Output: {
        require(State::Ready, m);
        Message r = reply_to(MessageType::Output, m.window);
        const std::string grid = p.output(m.window, m.number("t"), m.integer("output_index"));
        if (!grid.empty()) r.set("xdmf", grid);
        ep.send(std::move(r));
        break;
      }
      case MessageType::Checkpoint:
        // The reason's exact text is the spec's (section 6): an orchestrator may compare it.
        ep.send(make_error("not supported: CHECKPOINT"));
        break;
      case MessageType::Finish: {
        const std::string& reason = m.text("reason");
        if (reason != "done" && reason != "interrupted" && reason != "abort")
          throw ProtocolError("FINISH: reason '" + reason +
                              "' is none of done, interrupted and abort");
        if (started) p.finish(reason);
        ep.send(reply_to(MessageType::Finish));
        return 0;
      }
      case MessageType::Error:
        std::cerr << me << ": the orchestrator reported: "
                  << (m.meta.count("reason") ? m.meta.at("reason") : "?") << "\n";
        if (started) p.finish("abort");
        return 1;
      default:
        throw unexpected(m);
      }
    }
  } catch (const TimeoutError& e) {
    return fail(std::string(e.what()) + "; closing the output and stopping", "run", 1);
  } catch (const VersionError& e) {
    return fail(e.what(), "usage", 2);
  } catch (const hf::UsageError& e) {
    return fail(e.what(), "usage", 2);
  } catch (const std::exception& e) {
    return fail(e.what(), "run", 1);
  }
}

} // namespace hf::cp
