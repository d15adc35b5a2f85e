#include "coupled_run.hpp"
#include "console.hpp"
#include "core_claim.hpp"
#include "core_load.hpp"
#include "hf/command_line.hpp"
#include "hf/cp/endpoint.hpp"
#include "hf/cp/kinematics_filter.hpp"
#include "hf/cp/protocol_error.hpp"
#include "hf/cp/typed.hpp"
#include "hf/errors.hpp"
#include "hf/interrupt.hpp"
#include "hf/output_schema.hpp"
#include "hf/xdmf.hpp"
#include "placement.hpp"
#include "progress.hpp"
#include "run_summary.hpp"
#include "solver_process.hpp"
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace hf::orch {
namespace {

using cp::Message;
using cp::MessageType;
using cp::Millis;
using Clock = std::chrono::steady_clock;

const char* const kRoles[] = {"lbm", "dem"};

// Whether a process listens on the Unix socket at `path`: a socket file left behind refuses. The
// connection does not wait: a listener too busy to take it yet counts as one.
bool listened_on(const std::string& path) {
  sockaddr_un address{};
  if (path.size() >= sizeof address.sun_path) return true; // cannot tell: leave it
  address.sun_family = AF_UNIX;
  path.copy(address.sun_path, path.size());
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK, 0);
  if (fd < 0) return true;
  const bool refused =
      ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 &&
      errno == ECONNREFUSED;
  ::close(fd);
  return !refused;
}

// The default endpoints' sockets, /tmp/hydrofrac-PID.sock, that runs killed before they could
// remove them left behind: those whose process is gone and where nobody listens (a run in
// another PID namespace that shares /tmp is alive though its PID is not seen here).
void remove_stale_sockets() {
  std::error_code ec;
  for (std::filesystem::directory_iterator it("/tmp", ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::filesystem::directory_entry& entry = *it;
    const std::string name = entry.path().filename().string();
    const std::string head = "hydrofrac-", tail = ".sock";
    if (name.size() <= head.size() + tail.size() || name.rfind(head, 0) != 0 ||
        name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    const std::string digits = name.substr(head.size(), name.size() - head.size() - tail.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    std::error_code type_ec;
    if (!entry.is_socket(type_ec)) continue;
    std::error_code remove_ec; // another user's socket stays: /tmp keeps it from us
    if (::kill(static_cast<pid_t>(std::stol(digits)), 0) != 0 && errno == ESRCH &&
        !listened_on(entry.path().string()))
      std::filesystem::remove(entry.path(), remove_ec);
  }
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

Millis millis(double seconds) { // rounded up: a deadline never shorter than the case's
  return Millis(std::int64_t(std::ceil(seconds * 1000)));
}

class CoupledRun {
public:
  CoupledRun(const CaseFile& c, const CouplingConfig& cfg, const RunOptions& opt)
      : case_(c), cfg_(cfg), opt_(opt) {}

  int run();

private:
  void choose_placement();
  void start();
  void handshake();
  void configure();
  void exchange_static();
  void run_windows();
  void window_serial(std::int64_t k);
  void window_parallel(std::int64_t k);
  void send_lbm_step(std::int64_t k, double t);
  void send_dem_step(std::int64_t k, double t, std::int64_t forces_window);
  void output(std::int64_t windows_done);
  void finish(const std::string& reason);
  void abort(const std::string& reason);
  // `deadline_key`: the case key of the deadline, which a timeout's message names.
  Message expect(const std::string& role, MessageType type, double deadline_s, bool reply = false,
                 const char* deadline_key = "step_deadline");
  Message check_message(const std::string& role, Message m, MessageType type, bool reply);
  void accept_result(const std::string& role, const Message& m, std::int64_t k);
  [[noreturn]] void refuse(const std::string& role, const std::string& what);
  void send(const std::string& role, Message m);
  Millis deadline_millis(double seconds) const;
  void check_children();
  double window_time(std::int64_t windows_done) const;
  std::string where() const;

  const CaseFile& case_;
  const CouplingConfig& cfg_;
  RunOptions opt_;
  CoreClaim core_claim_; // the core of the messages, while the run lasts
  Placement placement_;
  std::unique_ptr<cp::OrchestratorEndpoint> endpoint_;
  std::map<std::string, std::unique_ptr<SolverProcess>> children_;
  std::map<std::string, std::string> derived_;
  Subcycling sub_;
  double dt_dem_stable_ = 0;
  std::int64_t window_ = -1;
  cp::Kinematics kinematics_;
  cp::Kinematics from_dem_;     // the DEM's last RESULT, merged into kinematics_
  cp::KinematicsFilter to_lbm_; // which of kinematics_ the LBM gets each window
  double move_limit_ = 0;       // move_tolerance in model length, 0 when off
  cp::Forces forces_;
  Health health_;
  Timings timings_;
  std::vector<std::string> xdmf_steps_;
  std::int64_t outputs_ = 0;
  std::unique_ptr<SeriesFile> series_;
  std::string status_ = "running";
  std::string failed_role_;         // the solver that ended the run, not to be waited for again
  std::set<std::string> finishing_; // told to FINISH: a clean exit is no failure
  std::set<std::string> greeted_;   // said HELLO: can be told to FINISH
  std::int64_t steps_[2] = {0, 0};  // LBM and DEM steps reported by the last RESULT
};

std::string CoupledRun::where() const {
  return window_ < 0 ? "during set-up" : "in window " + std::to_string(window_);
}

void CoupledRun::check_children() {
  // Before the first window there is nothing to finish: an interrupt ends the waits for the
  // solvers at once (it was seen only after the connect deadline, which may be long).
  if (window_ < 0 && InterruptGuard::interrupted())
    throw RunError("interrupted (Ctrl-C, SIGTERM or a closed output pipe) during set-up, before "
                   "the first window");
  for (auto& [role, p] : children_) {
    try {
      p->check_alive();
    } catch (const RunError&) {
      // Told to finish, a solver may answer and exit before the other has answered.
      if (finishing_.count(role) && p->exited_cleanly()) continue;
      failed_role_ = role;
      throw;
    }
  }
}

// A send that fails is the solver's failure; if it has died, its exit status says why. A killed
// process closes its socket before its exit status can be collected, so look for half a second.
void CoupledRun::send(const std::string& role, Message m) {
  try {
    endpoint_->send(role, std::move(m));
  } catch (const cp::ProtocolError& e) {
    for (int tries = 0; tries < 50; ++tries) {
      check_children();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    failed_role_ = role;
    throw RunError("solver '" + role + "' cannot be reached " + where() + ": " + e.what());
  }
}

// Tells `role` what was wrong with its message (PROTOCOL.md section 9) and ends the run.
void CoupledRun::refuse(const std::string& role, const std::string& what) {
  failed_role_ = role;
  try {
    endpoint_->send(role, cp::make_error(what), Millis(1000));
  } catch (const cp::ProtocolError&) {
  }
  throw RunError("solver '" + role + "' " + what + " " + where());
}

// The next message from `role`, which must be `type`; ERROR and anything else end the run.
Message CoupledRun::expect(const std::string& role, MessageType type, double deadline_s, bool reply,
                           const char* deadline_key) {
  Message m;
  try {
    m = endpoint_->receive_from(role, millis(deadline_s), [this] { check_children(); });
  } catch (const cp::TimeoutError& e) {
    failed_role_ = role;
    throw RunError(std::string(e.what()) + " " + where() + " (hung? raise [coupling] " +
                   deadline_key + " if it is only slow)");
  } catch (const cp::VersionError& e) {
    failed_role_ = e.peer.empty() ? role : e.peer;
    throw;
  } catch (const cp::ProtocolError& e) {
    // The other solver's message may be the bad one: it is the one to blame, and the one waited
    // for is told to finish (it was killed unwarned).
    failed_role_ = e.peer.empty() ? role : e.peer;
    throw RunError(std::string(e.what()) + " " + where());
  }
  return check_message(role, std::move(m), type, reply);
}

Message CoupledRun::check_message(const std::string& role, Message m, MessageType type,
                                  bool reply) {
  if (m.type == MessageType::Error) {
    failed_role_ = role;
    const auto it = m.meta.find("reason");
    const std::string text = "solver '" + role + "' reported an error " + where() + ": " +
                             (it == m.meta.end() ? "(no reason given)" : it->second);
    // A solver that refuses the case is a usage error of the whole run (exit code 2).
    if (m.meta.count("kind") && m.meta.at("kind") == "usage") throw UsageError(text);
    throw RunError(text);
  }
  if (m.type != type || m.is_reply() != reply)
    refuse(role, "sent " + m.label() + ", expected " + cp::type_name(std::uint16_t(type)) +
                     (reply ? "|REPLY" : ""));
  return m;
}

// The RESULT of window k: the window it answers, the solver's own step count (which the
// sub-cycling fixes exactly), and arrays of the right shape for the particle set.
void CoupledRun::accept_result(const std::string& role, const Message& m, std::int64_t k) {
  if (m.window != std::uint64_t(k))
    refuse(role, "answered with the RESULT of window " + std::to_string(m.window));
  const bool lbm = role == "lbm";
  const std::int64_t expected = (k + 1) * (lbm ? sub_.lbm_steps : sub_.dem_steps);
  const std::size_t n = kinematics_.index.size();
  try {
    const std::int64_t steps = m.integer("steps");
    if (steps != expected)
      refuse(role, "reports " + std::to_string(steps) + " steps after window " + std::to_string(k) +
                       "; the sub-cycling gives " + std::to_string(expected));
    steps_[lbm ? 0 : 1] = steps;
    if (lbm) {
      cp::forces_from(m, forces_);
      cp::require_state(m.label(), forces_);
      for (std::uint32_t i : forces_.index)
        if (i >= n)
          refuse(role,
                 "sent forces for particle " + std::to_string(i) + " of " + std::to_string(n));
      health_.update_lbm(m);
      health_.particles_from_lbm = std::int64_t(forces_.size());
      health_.bytes_from_lbm = std::int64_t(m.array_bytes());
      to_lbm_.felt(forces_);
    } else {
      // Every particle, or with send_moved only those that felt the fluid or moved.
      cp::kinematics_from(m, from_dem_);
      // Checked here, where the message is known: forwarded, it made the LBM refuse it as its
      // STEP's, and the run blamed the LBM.
      cp::require_state(m.label(), from_dem_);
      if (move_limit_ == 0 && from_dem_.size() != n)
        refuse(role, "sent the state of " + std::to_string(from_dem_.size()) + " particles of " +
                         std::to_string(n));
      if (!cp::merge_into(from_dem_, kinematics_))
        refuse(role, "sent the state of a particle beyond the " + std::to_string(n));
      health_.particles_from_dem = std::int64_t(from_dem_.size());
      health_.update_dem(m);
    }
  } catch (const cp::ProtocolError& e) {
    refuse(role, std::string("sent a bad RESULT: ") + e.what());
  }
}

// placement.hpp: pinned only if nothing rules it out, the messages on the least busy core, and
// only if no other run has pinned its own to any of these cores.
void CoupledRun::choose_placement() {
  PlacementRequest request;
  request.cores = allowed_cpus();
  request.wanted = cfg_.pin;
  request.serial = cfg_.scheme == Scheme::Serial;
  request.launches = !opt_.attach && !opt_.check;
  request.user_binding = openmp_binding_in_environment();
  request.user_wait_policy = std::getenv("OMP_WAIT_POLICY") != nullptr;
  if (plan_placement(request).message_core >= 0) {
    request.cores = least_busy_first(request.cores, 0.1);
    const char* tmp = std::getenv("TMPDIR");
    request.claim_refused = core_claim_.take(request.cores, tmp && *tmp ? tmp : "/tmp");
  }
  placement_ = plan_placement(request);
}

void CoupledRun::start() {
  // A check writes nothing: the solvers create their outputs only once the steps are set.
  if (!opt_.check) make_run_folder(cfg_.run_dir);
  std::string bind = cfg_.endpoint;
  if (bind.empty()) {
    if (opt_.attach) throw UsageError("--attach needs [coupling] endpoint = \"tcp://HOST:PORT\"");
    // ipc paths are limited to about 100 characters: keep the socket short, in /tmp.
    remove_stale_sockets();
    bind = "ipc:///tmp/hydrofrac-" + std::to_string(::getpid()) + ".sock";
  }
  choose_placement();
  // Before the endpoint: the I/O thread its socket starts takes this thread's core.
  if (placement_.message_core >= 0) bind_orchestrator(placement_.message_core);
  endpoint_ = std::make_unique<cp::OrchestratorEndpoint>(
      bind, std::vector<std::string>(std::begin(kRoles), std::end(kRoles)));
  print_lines(std::cout, "orchestrator: coupling endpoint " + endpoint_->endpoint());
  if (opt_.attach) {
    print_lines(std::cout, "orchestrator: waiting for solvers: start each with --connect " +
                               endpoint_->endpoint());
    return;
  }
  if (!placement_.note.empty()) print_lines(std::cout, placement_.note);
  for (const std::string role : kRoles) {
    const bool lbm = role == "lbm";
    std::vector<std::string> cmd = lbm ? cfg_.lbm_command : cfg_.dem_command;
    cmd.push_back("--connect");
    cmd.push_back(endpoint_->endpoint());
    // The DEM inherits this thread's core; the LBM gets its own cores and places.
    children_[role] =
        std::make_unique<SolverProcess>(role, cmd, lbm ? placement_.lbm_env : placement_.dem_env,
                                        lbm ? placement_.lbm : std::vector<int>{});
  }
}

void CoupledRun::handshake() {
  std::map<std::string, cp::Hello> hellos;
  const auto t0 = Clock::now();
  auto too_late = [&] {
    std::string missing;
    for (const std::string role : kRoles)
      if (!hellos.count(role)) missing += (missing.empty() ? "'" : ", '") + role + "'";
    std::ostringstream deadline;
    deadline.precision(15);
    deadline << cfg_.connect_deadline_s;
    return RunError("no HELLO from solver " + missing + " within [coupling] connect_deadline = " +
                    deadline.str() + " s; raise it if the solvers are only slow to start");
  };
  while (hellos.size() < 2) {
    const double left = cfg_.connect_deadline_s - seconds_since(t0);
    if (left <= 0) throw too_late();
    cp::Received r;
    try {
      r = endpoint_->receive(millis(left), [this] { check_children(); });
    } catch (const cp::TimeoutError&) {
      throw too_late(); // the deadline passed inside the wait
    } catch (const cp::ProtocolError& e) {
      failed_role_ = e.peer; // the sender, not told to finish
      throw;
    }
    // The endpoint hears no other role (kRoles).
    if (r.message.type != MessageType::Hello || r.message.is_reply() || hellos.count(r.role)) {
      failed_role_ = r.role;
      endpoint_->send(r.role,
                      cp::make_error("unexpected " + r.message.label() + " during the handshake"));
      throw RunError(
          "solver '" + r.role + "' sent " +
          (hellos.count(r.role) ? "a second HELLO" : r.message.label() + " instead of HELLO") +
          " during the handshake");
    }
    cp::Hello h;
    try {
      h = cp::hello_from(r.message);
    } catch (const cp::ProtocolError& e) {
      refuse(r.role, std::string("sent a bad HELLO: ") + e.what());
    }
    if (h.role != r.role)
      refuse(r.role, "connected as '" + r.role + "' but says it is '" + h.role + "' in HELLO");
    print_lines(std::cout, "orchestrator: " + r.role + " is " + h.name + " " + h.version +
                               " (protocol " + std::to_string(r.message.major) + "." +
                               std::to_string(r.message.minor) + ")");
    Message reply = cp::make_message(MessageType::Hello, true);
    reply.set("name", "orchestrator");
    reply.set("version", version_text());
    send(r.role, std::move(reply));
    hellos[r.role] = h;
    greeted_.insert(r.role);
  }
}

void CoupledRun::configure() {
  for (const std::string role : kRoles) {
    Message m = cp::make_message(MessageType::Config);
    m.set("stage", "case");
    m.set("case", case_.source_text());
    std::string overrides;
    for (const auto& o : case_.overrides()) overrides += o + "\n";
    if (!overrides.empty()) m.set("overrides", overrides);
    m.set("case_name", cfg_.case_path);
    m.set("run_dir", cfg_.run_dir);
    // In the serial scheme a solver waits while the other computes a window; PROTOCOL.md takes
    // up to 1e6 s, which a step_deadline above 499995 s would pass.
    m.set("solver_deadline", std::min(1e6, 2 * cfg_.step_deadline_s + 10));
    send(role, std::move(m));
  }
  double dt_lbm = 0;
  for (const std::string role : kRoles) {
    Message r =
        expect(role, MessageType::Config, cfg_.connect_deadline_s, true, "connect_deadline");
    for (const auto& [k, v] : r.meta)
      if (k.rfind("derived.", 0) == 0) derived_[role + "." + k.substr(8)] = v;
    // A solver's step, which the sub-cycling divides: refused here naming the solver (a NaN went
    // on to a usage error that named neither, a word to a bare "stod").
    const char* key = role == "lbm" ? "dt" : "dt_stable";
    double dt = 0;
    try {
      dt = r.number(key);
    } catch (const cp::ProtocolError& e) {
      refuse(role, std::string("sent a bad CONFIG reply: ") + e.what());
    }
    if (!(std::isfinite(dt) && dt > 0))
      refuse(role, "sent a CONFIG reply whose " + std::string(key) + " = " + r.text(key) +
                       " is not a positive time step");
    (role == "lbm" ? dt_lbm : dt_dem_stable_) = dt;
  }
  sub_ =
      subcycle(dt_lbm, cfg_.lbm_steps_per_window, dt_dem_stable_, cfg_.end_time, cfg_.end_time_at);
  std::ostringstream derived;
  print_derived(derived, derived_, sub_, dt_dem_stable_, cfg_);
  print_lines(std::cout, derived.str());
  if (opt_.check) return;
  for (const std::string role : kRoles) {
    Message m = cp::make_message(MessageType::Config);
    m.set("stage", "steps");
    m.set("dt", role == "lbm" ? sub_.dt_lbm : sub_.dt_dem);
    m.set("steps_per_window", role == "lbm" ? sub_.lbm_steps : sub_.dem_steps);
    m.set("windows", sub_.windows);
    m.set("t0", 0.0);
    send(role, std::move(m));
  }
  for (const std::string role : kRoles)
    expect(role, MessageType::Config, cfg_.connect_deadline_s, true, "connect_deadline");
}

void CoupledRun::exchange_static() {
  Message s = expect("dem", MessageType::Static, cfg_.step_deadline_s);
  cp::ParticleSet set;
  try {
    s.text("reason"); // required (PROTOCOL.md section 6)
    set = cp::particle_set_from(s);
    cp::require_state(s.label(), set);
  } catch (const cp::ProtocolError& e) {
    refuse("dem", std::string("sent a bad STATIC: ") + e.what()); // the LBM was blamed for it
  }
  kinematics_.index.resize(set.size());
  for (std::size_t i = 0; i < set.size(); ++i) kinematics_.index[i] = std::uint32_t(i);
  kinematics_.x = set.x;
  kinematics_.v = set.v;
  kinematics_.omega = set.omega;
  // The tolerance needs the LBM's lattice spacing; an LBM that does not report it gets every
  // particle every window.
  const auto dx = derived_.find("lbm.dx");
  move_limit_ = 0.0;
  if (dx != derived_.end()) {
    char* end = nullptr;
    const double spacing = std::strtod(dx->second.c_str(), &end);
    if (dx->second.empty() || *end != '\0' || !(std::isfinite(spacing) && spacing > 0))
      refuse("lbm", "sent derived.dx = '" + dx->second + "', which is not a lattice spacing");
    move_limit_ = cfg_.move_tolerance * spacing;
  }
  to_lbm_.reset(kinematics_, move_limit_);
  send("lbm", std::move(s));
  expect("lbm", MessageType::Static, cfg_.step_deadline_s, true);
  print_lines(std::cout, "orchestrator: " + std::to_string(set.size()) + " particles");
}

double CoupledRun::window_time(std::int64_t windows_done) const {
  return double(windows_done) * sub_.dt_window;
}

// The LBM's STEP of window k: the kinematics it is sent (all, or those that moved).
void CoupledRun::send_lbm_step(std::int64_t k, double t) {
  const cp::Kinematics& sent = to_lbm_.select(kinematics_);
  Message step = cp::to_message(sent, MessageType::Step, k);
  step.set("t", t);
  health_.particles_to_lbm = std::int64_t(sent.size());
  health_.bytes_to_lbm = std::int64_t(step.array_bytes());
  send("lbm", std::move(step));
}

// The DEM's STEP of window k with the forces of window forces_window (-1: none yet).
void CoupledRun::send_dem_step(std::int64_t k, double t, std::int64_t forces_window) {
  Message step = cp::to_message(forces_, MessageType::Step, k);
  step.set("t", t);
  if (move_limit_ > 0) step.set("send_moved", move_limit_);
  if (forces_window >= 0) step.set("forces_window", forces_window);
  send("dem", std::move(step));
}

void CoupledRun::window_serial(std::int64_t k) {
  const double t = window_time(k);
  auto t0 = Clock::now();
  send_lbm_step(k, t);
  Message lr = expect("lbm", MessageType::Result, cfg_.step_deadline_s);
  const double ex_l = seconds_since(t0);
  accept_result("lbm", lr, k);

  t0 = Clock::now();
  send_dem_step(k, t, k);
  Message dr = expect("dem", MessageType::Result, cfg_.step_deadline_s);
  const double ex_d = seconds_since(t0);
  accept_result("dem", dr, k);
  timings_.add_window(ex_l, health_.lbm_compute_s, ex_d, health_.dem_compute_s, false);
}

void CoupledRun::window_parallel(std::int64_t k) {
  const double t = window_time(k);
  const auto t0 = Clock::now();
  send_lbm_step(k, t);
  // The DEM advances with the forces of the previous window (none before the first).
  send_dem_step(k, t, k - 1);
  double ex[2] = {0, 0};
  Message results[2];
  // Whichever answers first; its arrival time is its exchange time.
  for (int got = 0; got < 2; ++got) {
    cp::Received r;
    try {
      r = endpoint_->receive(millis(cfg_.step_deadline_s), [this] { check_children(); });
    } catch (const cp::TimeoutError& e) {
      failed_role_ = ex[0] > 0 ? "dem" : "lbm";
      throw RunError(std::string(e.what()) + " " + where() + " (waiting for the " + failed_role_ +
                     "; raise [coupling] step_deadline if it is only slow)");
    } catch (const cp::ProtocolError& e) {
      failed_role_ = e.peer; // the sender, not told to finish; VersionError too
      throw;
    }
    const int i = r.role == "lbm" ? 0 : 1;
    if (ex[i] > 0) refuse(r.role, "sent a second message in one window");
    results[i] = check_message(r.role, std::move(r.message), MessageType::Result, false);
    ex[i] = seconds_since(t0);
  }
  accept_result("lbm", results[0], k);
  accept_result("dem", results[1], k);
  timings_.add_window(ex[0], health_.lbm_compute_s, ex[1], health_.dem_compute_s, true);
}

void CoupledRun::output(std::int64_t windows_done) {
  const auto t0 = Clock::now();
  const double t = window_time(windows_done);
  for (const std::string role : kRoles) {
    Message m = cp::make_message(MessageType::Output, false, std::uint64_t(windows_done));
    m.set("t", t);
    m.set("output_index", outputs_);
    send(role, std::move(m));
  }
  std::vector<std::string> grids;
  for (const std::string role : kRoles) {
    Message r = expect(role, MessageType::Output, cfg_.step_deadline_s, true);
    const auto it = r.meta.find("xdmf");
    if (it == r.meta.end()) continue;
    const std::string fault = xml_fault(it->second);
    if (!fault.empty()) refuse(role, "sent an OUTPUT reply whose xdmf grid is broken: " + fault);
    grids.push_back(it->second);
  }
  char name[32];
  std::snprintf(name, sizeof name, "step_%08lld", static_cast<long long>(windows_done));
  xdmf_steps_.push_back(spatial_collection(name, grids, t));
  write_xdmf(cfg_.run_dir + "/run.xmf", "run", xdmf_steps_);
  ++outputs_;
  timings_.output_s += seconds_since(t0);
}

void CoupledRun::run_windows() {
  const double interval = cfg_.output_interval > 0 ? cfg_.output_interval : cfg_.end_time / 10;
  series_ = std::make_unique<SeriesFile>(cfg_.run_dir + "/series.csv");
  // The loop's time includes the first output, which the output row counts (its share of a
  // short run came to over 100 %).
  const auto t0 = Clock::now();
  output(0);
  Progress progress(cfg_.progress_interval_s, sub_.windows);
  for (std::int64_t k = 0; k < sub_.windows; ++k) {
    window_ = k;
    if (cfg_.scheme == Scheme::Serial)
      window_serial(k);
    else
      window_parallel(k);
    series_->add(k + 1, window_time(k + 1), health_);
    // Kept current, so that a run that fails or is interrupted still reports its loop time.
    timings_.loop_s = seconds_since(t0);
    const bool last = k + 1 == sub_.windows;
    const bool due = std::floor(window_time(k + 1) / interval + 1e-9) >
                     std::floor(window_time(k) / interval + 1e-9);
    if (InterruptGuard::interrupted()) {
      // Counted as series.csv and run.json count them (k is the window's 0-based index).
      print_lines(std::cout, "orchestrator: interrupted after " + std::to_string(k + 1) + " of " +
                                 std::to_string(sub_.windows) + " windows; writing a final output");
      output(k + 1);
      status_ = "interrupted";
      return;
    }
    if (due || last) output(k + 1);
    progress.report(k + 1, window_time(k + 1), health_, last);
  }
  timings_.loop_s = seconds_since(t0);
  status_ = "done";
}

void CoupledRun::finish(const std::string& reason) {
  for (const std::string role : kRoles) {
    Message m = cp::make_message(MessageType::Finish);
    m.set("reason", reason);
    send(role, std::move(m));
    finishing_.insert(role);
  }
  for (const std::string role : kRoles)
    expect(role, MessageType::Finish, cfg_.step_deadline_s, true);
  for (auto& [role, p] : children_) {
    const std::string how = p->wait_or_kill(10.0);
    if (how != describe_status(0)) {
      failed_role_ = role;
      throw RunError("solver '" + role + "' " + how + " after FINISH");
    }
  }
}

// Tells every solver still there to finish (so it closes its output), waits a little, then kills;
// one that never said HELLO cannot be told and is killed at once.
void CoupledRun::abort(const std::string& reason) {
  if (!endpoint_) return;
  std::vector<std::string> told;
  for (const std::string role : kRoles) {
    if (role == failed_role_ || !greeted_.count(role)) continue;
    auto it = children_.find(role);
    if (it != children_.end()) {
      try {
        it->second->check_alive();
      } catch (const RunError&) {
        continue;
      }
    }
    Message m = cp::make_message(MessageType::Finish);
    m.set("reason", reason);
    try {
      endpoint_->send(role, m, Millis(500));
      told.push_back(role);
    } catch (const cp::ProtocolError&) {
    }
  }
  const auto t0 = Clock::now();
  for (const auto& role : told) {
    const double left = 5.0 - seconds_since(t0);
    if (left <= 0) break;
    // Only this solver's death may cut the wait short.
    auto alive = [&] {
      auto it = children_.find(role);
      if (it != children_.end()) it->second->check_alive();
    };
    try {
      for (;;) {
        Message m = endpoint_->receive_from(role, millis(left), alive);
        if (m.type == MessageType::Finish) break;
      }
    } catch (const std::exception&) {
    }
  }
  for (auto& [role, p] : children_) p->wait_or_kill(greeted_.count(role) ? 3.0 : 0.0);
}

int CoupledRun::run() {
  const auto t0 = Clock::now();
  // Ctrl-C, or SIGTERM as a batch system sends it before it kills a job: both end the run after
  // the window at hand, with a final output (during the set-up, at once: check_children).
  const InterruptGuard guard;
  int code = 0;
  try {
    start();
    handshake();
    configure();
    if (opt_.check) {
      finish("done");
      return 0;
    }
    exchange_static();
    run_windows();
    finish(status_ == "done" ? "done" : "interrupted");
  } catch (const cp::VersionError& e) {
    print_lines(std::cerr, std::string("orchestrator: ") +
                               (window_ < 0 ? "error: " : "run failed " + where() + ": ") +
                               e.what());
    status_ = "failed: " + std::string(e.what());
    abort("abort");
    code = window_ < 0 ? 2 : 1; // PROTOCOL.md section 9: once steps have run, a run-time failure
  } catch (const UsageError& e) {
    print_lines(std::cerr, std::string("orchestrator: error: ") + e.what());
    status_ = "failed: " + std::string(e.what());
    abort("abort");
    code = 2;
  } catch (const std::exception& e) {
    print_lines(std::cerr, "orchestrator: run failed " + where() + ": " + e.what());
    status_ = "failed: " + std::string(e.what());
    abort("abort");
    code = 1;
  }
  timings_.total_s = seconds_since(t0);
  if (!opt_.check && window_ >= 0) {
    std::ostringstream table;
    timings_.print(table);
    print_lines(std::cout, table.str());
    write_run_json(cfg_.run_dir + "/run.json", case_.name(), cfg_, sub_, dt_dem_stable_, derived_,
                   timings_, health_,
                   window_ + (status_ == "done" || status_ == "interrupted" ? 1 : 0), steps_[0],
                   steps_[1], status_, placement_.note);
  }
  return code;
}

} // namespace

int run_coupled(const CaseFile& c, const CouplingConfig& cfg, const RunOptions& options) {
  CoupledRun run(c, cfg, options);
  return run.run();
}

} // namespace hf::orch
