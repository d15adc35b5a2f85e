#include "hf/cp/endpoint.hpp"
#include "hf/cp/codec.hpp"
#include "hf/cp/protocol_error.hpp"

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <algorithm>
#include <filesystem>
#include <system_error>

namespace hf::cp {
namespace {

using Clock = std::chrono::steady_clock;
// Polls are sliced so that liveness checks run at least this often while waiting.
constexpr Millis kPollSlice(20);

// ZeroMQ allocates each received frame; a window's arrays are a few hundred kB, which glibc
// serves by mmap, or from a thread arena that it shrinks again, so every message paid its page
// faults anew (on borehole_paper a third of the window loop went to messages). Frames below
// 32 MiB (glibc's largest mmap threshold on 64-bit) now come from the heap, and freed memory
// stays there for the next window: the messages' time halved. The trim threshold is set only if
// the mmap threshold was taken, since setting either turns glibc's own adjustment off. Once per
// process, before the first socket; elsewhere than glibc nothing changes.
void keep_frames_in_heap() {
#ifdef __GLIBC__
  static const bool done = [] {
    return mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1 && mallopt(M_TRIM_THRESHOLD, 128 << 20) == 1;
  }();
  (void)done;
#endif
}

void configure(zmq::socket_t& s) {
  keep_frames_in_heap();
  s.set(zmq::sockopt::linger, 1000);
  s.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(kMaxFrameBytes));
}

// Receives all remaining frames of a multipart message that has started to arrive.
void receive_rest(zmq::socket_t& s, std::vector<zmq::message_t>& frames) {
  while (s.get(zmq::sockopt::rcvmore)) {
    zmq::message_t f;
    if (!s.recv(f, zmq::recv_flags::none)) throw ProtocolError("multipart message cut short");
    frames.push_back(std::move(f));
  }
}

void send_frames(zmq::socket_t& s, std::vector<zmq::message_t>& frames, Millis timeout,
                 const std::string& peer, const std::string& label) {
  s.set(zmq::sockopt::sndtimeo, static_cast<int>(timeout.count()));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto flags = i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none;
    zmq::send_result_t r;
    try {
      r = s.send(frames[i], flags);
    } catch (const zmq::error_t& e) {
      throw ProtocolError("sending " + label + " to " + peer + ": " + e.what());
    }
    if (!r)
      throw TimeoutError("sending " + label + " to " + peer + ": no progress within " +
                         std::to_string(timeout.count()) + " ms");
  }
}

// One poll; a signal (Ctrl-C, handled by the caller) counts as a poll that saw nothing.
bool poll_once(zmq::pollitem_t& item, Millis timeout) {
  item.revents = 0;
  try {
    zmq::poll(&item, 1, timeout);
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) throw;
  }
  return (item.revents & ZMQ_POLLIN) != 0;
}

std::string resolve_endpoint(zmq::socket_t& s, const std::string& requested) {
  return requested.rfind("tcp://", 0) == 0 ? s.get(zmq::sockopt::last_endpoint) : requested;
}

} // namespace

OrchestratorEndpoint::OrchestratorEndpoint(const std::string& endpoint,
                                           std::vector<std::string> roles)
    : context_(1), socket_(context_, zmq::socket_type::router), roles_(std::move(roles)) {
  configure(socket_);
  socket_.set(zmq::sockopt::router_mandatory, 1);
  try {
    socket_.bind(endpoint);
  } catch (const zmq::error_t& e) {
    throw hf::UsageError("cannot bind coupling endpoint '" + endpoint + "': " + e.what());
  }
  endpoint_ = resolve_endpoint(socket_, endpoint);
}

OrchestratorEndpoint::~OrchestratorEndpoint() {
  socket_.close();
  if (endpoint_.rfind("ipc://", 0) == 0) {
    std::error_code ignored; // already gone is fine
    std::filesystem::remove(endpoint_.substr(6), ignored);
  }
}

void OrchestratorEndpoint::send(const std::string& role, const Message& message, Millis timeout) {
  send_encoded(role, encode(message), message.label(), timeout);
}

void OrchestratorEndpoint::send(const std::string& role, Message&& message, Millis timeout) {
  const std::string label = message.label();
  send_encoded(role, encode(std::move(message)), label, timeout);
}

void OrchestratorEndpoint::send_encoded(const std::string& role, std::vector<zmq::message_t> body,
                                        const std::string& label, Millis timeout) {
  std::vector<zmq::message_t> frames;
  frames.reserve(body.size() + 1);
  frames.emplace_back(role.data(), role.size());
  for (auto& f : body) frames.push_back(std::move(f));
  send_frames(socket_, frames, timeout, role, label);
}

Received OrchestratorEndpoint::receive_frames(Millis timeout, const std::function<void()>& idle) {
  const auto deadline = Clock::now() + timeout;
  zmq::pollitem_t item{static_cast<void*>(socket_), 0, ZMQ_POLLIN, 0};
  auto wait_readable = [&] {
    for (;;) {
      const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now());
      if (left.count() <= 0)
        throw TimeoutError("no message from any solver within " + std::to_string(timeout.count()) +
                           " ms");
      poll_once(item, std::min(left, kPollSlice));
      if (item.revents & ZMQ_POLLIN) return;
      if (idle) idle();
    }
  };
  for (;;) {
    wait_readable();
    std::vector<zmq::message_t> frames;
    zmq::message_t id;
    if (!socket_.recv(id, zmq::recv_flags::dontwait))
      throw ProtocolError("poll said ready, receive failed");
    receive_rest(socket_, frames);
    const std::string role = id.to_string();
    auto answer = [&](const std::string& reason) {
      try {
        send(role, make_error(reason), Millis(1000));
      } catch (const ProtocolError&) {
      }
    };
    if (!roles_.empty() && std::find(roles_.begin(), roles_.end(), role) == roles_.end()) {
      std::string known;
      for (const std::string& r : roles_) known += (known.empty() ? "" : " or ") + r;
      answer("unknown role '" + role + "': expected " + known);
      continue;
    }
    try {
      return Received{role, decode(frames, "solver '" + role + "'")};
    } catch (ProtocolError& e) {
      // PROTOCOL.md section 9: the receiver answers ERROR naming the check, then stops.
      answer(e.what());
      e.peer = role;
      throw;
    }
  }
}

Received OrchestratorEndpoint::receive(Millis timeout, const std::function<void()>& idle) {
  for (auto& [role, queue] : pending_) {
    if (queue.empty()) continue;
    Received r{role, std::move(queue.front())};
    queue.pop_front();
    return r;
  }
  return receive_frames(timeout, idle);
}

Message OrchestratorEndpoint::receive_from(const std::string& role, Millis timeout,
                                           const std::function<void()>& idle) {
  auto& queue = pending_[role];
  if (!queue.empty()) {
    Message m = std::move(queue.front());
    queue.pop_front();
    return m;
  }
  const auto deadline = Clock::now() + timeout;
  try {
    for (;;) {
      const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now());
      if (left.count() <= 0) throw TimeoutError("");
      Received r = receive_frames(left, idle);
      if (r.role == role) return std::move(r.message);
      pending_[r.role].push_back(std::move(r.message));
    }
  } catch (const TimeoutError&) {
    throw TimeoutError("solver '" + role + "' sent nothing within " +
                       std::to_string(timeout.count()) + " ms");
  }
}

SolverEndpoint::SolverEndpoint(const std::string& endpoint, const std::string& role)
    : context_(1), socket_(context_, zmq::socket_type::dealer), role_(role) {
  configure(socket_);
  socket_.set(zmq::sockopt::routing_id, role);
  try {
    socket_.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw hf::UsageError("cannot connect to coupling endpoint '" + endpoint + "': " + e.what());
  }
}

void SolverEndpoint::send(const Message& message, Millis timeout) {
  auto frames = encode(message);
  send_frames(socket_, frames, timeout, "the orchestrator", message.label());
}

void SolverEndpoint::send(Message&& message, Millis timeout) {
  const std::string label = message.label();
  auto frames = encode(std::move(message));
  send_frames(socket_, frames, timeout, "the orchestrator", label);
}

Message SolverEndpoint::receive(Millis timeout) {
  zmq::pollitem_t item{static_cast<void*>(socket_), 0, ZMQ_POLLIN, 0};
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now());
    if (left.count() <= 0 || poll_once(item, left)) break;
  }
  if (!(item.revents & ZMQ_POLLIN))
    throw TimeoutError("solver '" + role_ + "': no message from the orchestrator within " +
                       std::to_string(timeout.count()) + " ms");
  std::vector<zmq::message_t> frames(1);
  if (!socket_.recv(frames[0], zmq::recv_flags::dontwait))
    throw ProtocolError("poll said ready, receive failed");
  receive_rest(socket_, frames);
  return decode(frames, "the orchestrator");
}

} // namespace hf::cp
