// Deadlines: every wait ends with an error soon after its deadline.
#include "hf/cp/codec.hpp"
#include "hf/cp/endpoint.hpp"
#include "hf/cp/protocol_error.hpp"
#include <chrono>
#include <gtest/gtest.h>
#include <iterator>
#include <unistd.h>
#include <zmq_addon.hpp>

using namespace hf::cp;
using Clock = std::chrono::steady_clock;

namespace {
std::string ipc_endpoint(const std::string& tag) {
  return "ipc:///tmp/hfcp_test_" + tag + "_" + std::to_string(::getpid());
}
double elapsed_ms(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
} // namespace

// Margin: 100 ms past a 300 ms deadline, generous for a shared 2-core machine.
TEST(Deadline, OrchestratorReceiveTimesOut) {
  OrchestratorEndpoint orch(ipc_endpoint("orch"));
  const auto t0 = Clock::now();
  EXPECT_THROW(orch.receive(Millis(300)), TimeoutError);
  EXPECT_GE(elapsed_ms(t0), 299.0);
  EXPECT_LT(elapsed_ms(t0), 400.0);
}

TEST(Deadline, ReceiveFromNamesTheSilentSolver) {
  OrchestratorEndpoint orch("tcp://127.0.0.1:0");
  const auto t0 = Clock::now();
  try {
    orch.receive_from("dem", Millis(200));
    FAIL();
  } catch (const TimeoutError& e) {
    EXPECT_NE(std::string(e.what()).find("solver 'dem' sent nothing within 200 ms"),
              std::string::npos);
  }
  EXPECT_LT(elapsed_ms(t0), 300.0);
}

TEST(Deadline, IdleHookRunsWhileWaitingAndMayAbort) {
  OrchestratorEndpoint orch(ipc_endpoint("idle"));
  int calls = 0;
  auto idle = [&] {
    if (++calls == 3) throw hf::RunError("child died");
  };
  EXPECT_THROW(orch.receive(Millis(5000), idle), hf::RunError);
  EXPECT_EQ(calls, 3);
}

TEST(Deadline, SolverReceiveTimesOut) {
  SolverEndpoint solver(ipc_endpoint("nobody"), "lbm");
  const auto t0 = Clock::now();
  EXPECT_THROW(solver.receive(Millis(250)), TimeoutError);
  EXPECT_LT(elapsed_ms(t0), 350.0);
}

TEST(Deadline, SendToAnUnknownRoleFailsAtOnce) {
  OrchestratorEndpoint orch(ipc_endpoint("unknown"));
  EXPECT_THROW(orch.send("dem", make_message(MessageType::Finish)), ProtocolError);
}

namespace {
// A peer of routing id `id` that has sent 7 bytes no message has.
zmq::socket_t sending_garbage(zmq::context_t& ctx, const std::string& id,
                              const std::string& endpoint) {
  zmq::socket_t s(ctx, zmq::socket_type::dealer);
  s.set(zmq::sockopt::routing_id, id);
  s.set(zmq::sockopt::linger, 0);
  s.connect(endpoint);
  s.send(zmq::buffer(std::string("garbage")), zmq::send_flags::none);
  return s;
}
} // namespace

// On a tcp:// endpoint anyone may connect: a stray peer's garbage ended the run, where its valid
// HELLO was only refused.
TEST(Endpoint, APeerOfNoKnownRoleIsAnsweredAndNotHeard) {
  OrchestratorEndpoint orch("tcp://127.0.0.1:0", {"dem", "lbm"});
  zmq::context_t ctx(1);
  zmq::socket_t stray = sending_garbage(ctx, "xyz", orch.endpoint());
  // The wait hears the stray's frame, answers it and goes on waiting (it ended the wait before).
  EXPECT_THROW(orch.receive(Millis(1500)), TimeoutError);
  SolverEndpoint dem(orch.endpoint(), "dem");
  dem.send(make_message(MessageType::Hello));
  const Received r = orch.receive(Millis(2000));
  EXPECT_EQ(r.role, "dem");
  EXPECT_EQ(r.message.type, MessageType::Hello);
  zmq::pollitem_t item{static_cast<void*>(stray), 0, ZMQ_POLLIN, 0};
  ASSERT_EQ(zmq::poll(&item, 1, std::chrono::milliseconds(2000)), 1);
  std::vector<zmq::message_t> answer;
  ASSERT_TRUE(zmq::recv_multipart(stray, std::back_inserter(answer)));
  const Message error = decode(answer, "the orchestrator");
  EXPECT_EQ(error.type, MessageType::Error);
  EXPECT_EQ(error.text("reason"), "unknown role 'xyz': expected dem or lbm");
}

// A bad message names the peer that sent it: the orchestrator may be waiting for the other one.
TEST(Endpoint, ABadMessageNamesItsSender) {
  OrchestratorEndpoint orch("tcp://127.0.0.1:0", {"dem", "lbm"});
  zmq::context_t ctx(1);
  zmq::socket_t dem = sending_garbage(ctx, "dem", orch.endpoint());
  try {
    orch.receive_from("lbm", Millis(2000));
    ADD_FAILURE() << "garbage accepted";
  } catch (const TimeoutError&) {
    ADD_FAILURE() << "garbage not seen";
  } catch (const ProtocolError& e) {
    EXPECT_EQ(e.peer, "dem");
  }
}

TEST(Endpoint, MessagesFromAnotherRoleWaitInTheQueue) {
  OrchestratorEndpoint orch("tcp://127.0.0.1:0");
  SolverEndpoint dem(orch.endpoint(), "dem");
  SolverEndpoint lbm(orch.endpoint(), "lbm");
  dem.send(make_message(MessageType::Hello));
  // The DEM's HELLO arrives first; asking for the LBM's keeps it queued.
  Received first = orch.receive(Millis(2000));
  EXPECT_EQ(first.role, "dem");
  dem.send(make_message(MessageType::Result, false, 1));
  // Waiting for the LBM while only the DEM has sent: the DEM's RESULT arrives during the wait and
  // is queued, and the wait ends without a message.
  EXPECT_THROW(orch.receive_from("lbm", Millis(300)), TimeoutError);
  lbm.send(make_message(MessageType::Result, false, 2));
  EXPECT_EQ(orch.receive_from("lbm", Millis(2000)).window, 2u);
  EXPECT_EQ(orch.receive_from("dem", Millis(2000)).window, 1u);
}
