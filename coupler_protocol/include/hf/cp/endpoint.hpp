// The two ends of the protocol (PROTOCOL.md section 1): the orchestrator's ROUTER and a solver's
// DEALER. Every wait has a deadline; nothing here can block forever.
#pragma once
#include "hf/cp/message.hpp"
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <vector>
#include <zmq.hpp>

namespace hf::cp {

using Millis = std::chrono::milliseconds;

struct Received {
  std::string role;
  Message message;
};

class OrchestratorEndpoint {
public:
  // Binds `endpoint` (ipc://PATH or tcp://HOST:PORT; port 0 or * picks a free one). With
  // `roles`, a peer connected under any other routing id is answered ERROR and never heard: on a
  // tcp:// endpoint anyone may connect, and a stray one's garbage would end the run.
  explicit OrchestratorEndpoint(const std::string& endpoint, std::vector<std::string> roles = {});
  // Closes the socket; an ipc:// endpoint's socket file goes with it.
  ~OrchestratorEndpoint();
  OrchestratorEndpoint(const OrchestratorEndpoint&) = delete;
  OrchestratorEndpoint& operator=(const OrchestratorEndpoint&) = delete;
  // The bound endpoint, with the port filled in when it was picked.
  const std::string& endpoint() const { return endpoint_; }

  // Sends to the solver of `role`; throws ProtocolError if it is not connected or the send times
  // out.
  void send(const std::string& role, const Message& message, Millis timeout = Millis(5000));
  void send(const std::string& role, Message&& message, Millis timeout = Millis(5000));
  // The next message from any solver. `idle` runs between short polls (for liveness checks of the
  // solver processes) and may throw. Throws TimeoutError past `timeout`, and ProtocolError, with
  // its peer, for a message that breaks the protocol (after answering it ERROR).
  Received receive(Millis timeout, const std::function<void()>& idle = {});
  // The next message from `role`; messages from others wait in a queue.
  Message receive_from(const std::string& role, Millis timeout,
                       const std::function<void()>& idle = {});

private:
  void send_encoded(const std::string& role, std::vector<zmq::message_t> frames,
                    const std::string& label, Millis timeout);
  Received receive_frames(Millis timeout, const std::function<void()>& idle);
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::string endpoint_;
  std::vector<std::string> roles_;
  std::map<std::string, std::deque<Message>> pending_;
};

class SolverEndpoint {
public:
  // Connects a DEALER with routing id `role` to the orchestrator at `endpoint`.
  SolverEndpoint(const std::string& endpoint, const std::string& role);
  void send(const Message& message, Millis timeout = Millis(5000));
  void send(Message&& message, Millis timeout = Millis(5000));
  // The next message from the orchestrator; throws TimeoutError past `timeout`.
  Message receive(Millis timeout);
  const std::string& role() const { return role_; }

private:
  zmq::context_t context_;
  zmq::socket_t socket_;
  std::string role_;
};

} // namespace hf::cp
