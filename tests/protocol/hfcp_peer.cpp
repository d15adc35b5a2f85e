// One side of a scripted HFCP run (handshake, STATIC, windows, CHECKPOINT refused, FINISH), for the
// two-process and interoperability tests. Exit 0 when every array arrived bit for bit, 1 otherwise.
//   hfcp_peer orchestrator ENDPOINT ITEMS WINDOWS   (prints "endpoint=..." once bound)
//   hfcp_peer solver ENDPOINT ITEMS WINDOWS
#include "hf/cp/endpoint.hpp"
#include "hf/cp/protocol_error.hpp"
#include "hf/cp/typed.hpp"
#include "pattern.hpp"
#include <iostream>
#include <numeric>

using namespace hf::cp;
using hf::cp::test::pattern;
using hf::cp::test::same_bits;

namespace {

const std::string kCase = "[lbm]\ntau = 0.8 # a \\ backslash\n\n[dem]\nseed = 7\n";
const Millis kWait(10000);

void expect(bool ok, const std::string& what) {
  if (!ok) throw ProtocolError("check failed: " + what);
}

Kinematics kinematics(std::uint64_t n, std::uint64_t window) {
  Kinematics k;
  k.index.resize(n);
  std::iota(k.index.begin(), k.index.end(), 0u);
  k.x = pattern(n, 2, window, 1);
  k.v = pattern(n, 2, window, 2);
  k.omega = pattern(n, 1, window, 3);
  return k;
}

Forces forces(std::uint64_t n, std::uint64_t window) {
  Forces f;
  f.index.resize(n);
  std::iota(f.index.begin(), f.index.end(), 0u);
  f.force = pattern(n, 2, window, 4);
  f.torque = pattern(n, 1, window, 5);
  return f;
}

void run_orchestrator(const std::string& endpoint, std::uint64_t n, std::uint64_t windows) {
  OrchestratorEndpoint orch(endpoint);
  std::cout << "endpoint=" << orch.endpoint() << std::endl;
  Received hello = orch.receive(kWait);
  expect(hello.message.type == MessageType::Hello, "first message is HELLO");
  expect(hello_from(hello.message).role == hello.role, "HELLO role matches routing id");
  const std::string role = hello.role;
  Message reply = make_message(MessageType::Hello, true);
  reply.set("name", "hfcp_peer");
  reply.set("version", "1.0");
  orch.send(role, reply);

  Message config = make_message(MessageType::Config);
  config.set("stage", "case");
  config.set("case", kCase);
  config.set("case_name", "pair");
  orch.send(role, config);
  Message answer = orch.receive_from(role, kWait);
  expect(answer.type == MessageType::Config && answer.is_reply(), "CONFIG|REPLY");
  expect(answer.text("derived.case_echo") == kCase, "case text survives the metadata escapes");
  expect(answer.number("dt") == 0.125, "dt");

  Message steps = make_message(MessageType::Config);
  steps.set("stage", "steps");
  steps.set("dt", 0.125);
  steps.set("steps_per_window", std::int64_t(3));
  steps.set("windows", std::int64_t(windows));
  steps.set("t0", 0.0);
  orch.send(role, steps);
  expect(orch.receive_from(role, kWait).is_reply(), "CONFIG steps answered");

  ParticleSet set;
  for (std::uint64_t i = 0; i < n; ++i) set.id.push_back(i * 3 + 1);
  set.radius = pattern(n, 1, 0, 6);
  set.x = pattern(n, 2, 0, 7);
  set.v = pattern(n, 2, 0, 8);
  set.omega = pattern(n, 1, 0, 9);
  orch.send(role, to_message(set));
  expect(orch.receive_from(role, kWait).type == MessageType::Static, "STATIC|REPLY");

  for (std::uint64_t k = 0; k < windows; ++k) {
    Message step = to_message(kinematics(n, k), MessageType::Step, k);
    step.set("t", 0.375 * k);
    orch.send(role, step);
    Message result = orch.receive_from(role, kWait);
    expect(result.type == MessageType::Result && result.window == k,
           "RESULT of window " + std::to_string(k));
    Forces got = forces_from(result);
    Forces want = forces(n, k);
    expect(got.index == want.index, "RESULT index");
    expect(same_bits(got.force, want.force) && same_bits(got.torque, want.torque),
           "RESULT arrays bit for bit");
    expect(same_bits(result.array<double>("x_echo", 2), kinematics(n, k).x),
           "echo of STEP x bit for bit");
  }

  orch.send(role, make_message(MessageType::Checkpoint));
  Message refused = orch.receive_from(role, kWait);
  expect(refused.type == MessageType::Error &&
             refused.text("reason").rfind("not supported", 0) == 0,
         "CHECKPOINT answered with ERROR not supported");
  Message finish = make_message(MessageType::Finish);
  finish.set("reason", "done");
  orch.send(role, finish);
  expect(orch.receive_from(role, kWait).type == MessageType::Finish, "FINISH|REPLY");
}

void run_solver(const std::string& endpoint, std::uint64_t n, std::uint64_t windows) {
  SolverEndpoint solver(endpoint, "lbm");
  solver.send(to_message(Hello{"lbm", "hfcp_peer", "1.0", ""}));
  expect(solver.receive(kWait).is_reply(), "HELLO|REPLY");
  Message config = solver.receive(kWait);
  expect(config.text("stage") == "case", "CONFIG stage=case");
  Message answer = make_message(MessageType::Config, true);
  answer.set("dt", 0.125);
  answer.set("derived.case_echo", config.text("case"));
  solver.send(answer);
  Message steps = solver.receive(kWait);
  expect(steps.text("stage") == "steps" && steps.integer("windows") == std::int64_t(windows),
         "CONFIG steps");
  Message ok = make_message(MessageType::Config, true);
  ok.set("stage", "steps");
  solver.send(ok);
  ParticleSet set = particle_set_from(solver.receive(kWait));
  expect(set.size() == n && set.id.back() == (n - 1) * 3 + 1, "STATIC ids");
  expect(same_bits(set.x, pattern(n, 2, 0, 7)) && same_bits(set.omega, pattern(n, 1, 0, 9)),
         "STATIC arrays bit for bit");
  solver.send(make_message(MessageType::Static, true));
  for (std::uint64_t k = 0; k < windows; ++k) {
    Message step = solver.receive(kWait);
    expect(step.type == MessageType::Step && step.window == k,
           "STEP of window " + std::to_string(k));
    Kinematics got = kinematics_from(step);
    Kinematics want = kinematics(n, k);
    expect(got.index == want.index && same_bits(got.x, want.x) && same_bits(got.v, want.v) &&
               same_bits(got.omega, want.omega),
           "STEP arrays bit for bit");
    Message result = to_message(forces(n, k), MessageType::Result, k);
    result.add_array("x_echo", 2, got.x);
    solver.send(result);
  }
  for (;;) {
    Message m = solver.receive(kWait);
    if (m.type == MessageType::Checkpoint) {
      solver.send(make_error("not supported: CHECKPOINT"));
    } else if (m.type == MessageType::Finish) {
      solver.send(make_message(MessageType::Finish, true));
      return;
    } else {
      throw ProtocolError("unexpected " + m.label());
    }
  }
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::cerr << "usage: hfcp_peer orchestrator|solver ENDPOINT ITEMS WINDOWS\n";
    return 2;
  }
  const std::string mode = argv[1];
  const auto n = std::stoull(argv[3]);
  const auto windows = std::stoull(argv[4]);
  try {
    if (mode == "orchestrator")
      run_orchestrator(argv[2], n, windows);
    else
      run_solver(argv[2], n, windows);
  } catch (const std::exception& e) {
    std::cerr << "hfcp_peer " << mode << ": " << e.what() << "\n";
    return 1;
  }
  std::cout << "hfcp_peer " << mode << ": ok\n";
  return 0;
}
