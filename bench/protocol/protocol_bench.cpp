// One coupling window's exchange at the reference scene's size (kinematics out, force and torque
// back) through the protocol library, against a bare ZeroMQ multipart ping-pong of the same bytes,
// over ipc:// and tcp://127.0.0.1. One JSON object per line.
//   protocol_bench [--quick] [--particles N] [--rounds R]
#include "hf/cp/codec.hpp"
#include "hf/cp/endpoint.hpp"
#include "hf/cp/typed.hpp"

#include "count_argument.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <string>
#include <thread>
#include <unistd.h>

using namespace hf::cp;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

Kinematics make_kinematics(std::size_t n) {
  Kinematics k;
  k.index.resize(n);
  std::iota(k.index.begin(), k.index.end(), 0u);
  k.x.resize(2 * n);
  k.v.resize(2 * n);
  k.omega.resize(n);
  for (std::size_t i = 0; i < 2 * n; ++i) k.x[i] = 0.001 * i, k.v[i] = -0.5 * i;
  return k;
}

// Protocol library: the solver thread decodes each STEP and answers a RESULT it encodes.
double protocol_round_trip_us(const std::string& endpoint, std::size_t n, int rounds) {
  OrchestratorEndpoint orch(endpoint);
  const std::string bound = orch.endpoint();
  std::thread solver([&] {
    SolverEndpoint s(bound, "lbm");
    s.send(make_message(MessageType::Hello));
    Forces f;
    f.index.resize(n);
    std::iota(f.index.begin(), f.index.end(), 0u);
    f.force.assign(2 * n, 1.0);
    f.torque.assign(n, 2.0);
    Kinematics k;
    for (int r = 0; r < rounds; ++r) {
      Message step = s.receive(Millis(10000));
      kinematics_from(step, k);
      s.send(to_message(f, MessageType::Result, step.window));
    }
  });
  orch.receive_from("lbm", Millis(10000));
  const Kinematics k = make_kinematics(n);
  std::vector<double> us;
  Forces back;
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = Clock::now();
    orch.send("lbm", to_message(k, MessageType::Step, r));
    forces_from(orch.receive_from("lbm", Millis(10000)), back);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    if (back.size() != n) std::abort();
  }
  solver.join();
  return median(std::vector<double>(us.begin() + rounds / 10, us.end()));
}

// Bare ZeroMQ: the same frame sizes sent zero-copy from ready buffers, no encoding or checks: the
// floor that any message layer over ZeroMQ can reach.
double bare_round_trip_us(const std::string& endpoint, std::size_t n, int rounds) {
  // The buffers outlive every send: ZeroMQ need not free them.
  auto keep = [](void*, void*) {};
  zmq::context_t ctx(1);
  zmq::socket_t router(ctx, zmq::socket_type::router);
  router.bind(endpoint);
  const std::string bound =
      endpoint.rfind("tcp", 0) == 0 ? router.get(zmq::sockopt::last_endpoint) : endpoint;
  const std::vector<std::size_t> out_sizes = {
      kHeaderSize, 4 * kManifestEntrySize, 8, 4 * n, 16 * n, 16 * n, 8 * n};
  const std::vector<std::size_t> back_sizes = {
      kHeaderSize, 3 * kManifestEntrySize, 0, 4 * n, 16 * n, 8 * n};
  std::thread solver([&] {
    zmq::context_t c(1);
    zmq::socket_t dealer(c, zmq::socket_type::dealer);
    dealer.set(zmq::sockopt::routing_id, "lbm");
    dealer.connect(bound);
    dealer.send(zmq::str_buffer("hi"));
    std::vector<std::vector<char>> back;
    for (auto s : back_sizes) back.emplace_back(s, 1);
    for (int r = 0; r < rounds; ++r) {
      std::vector<zmq::message_t> in;
      do {
        in.emplace_back();
        (void)dealer.recv(in.back());
      } while (dealer.get(zmq::sockopt::rcvmore));
      for (std::size_t i = 0; i < back.size(); ++i)
        dealer.send(zmq::message_t(back[i].data(), back[i].size(), keep, nullptr),
                    i + 1 < back.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    }
  });
  zmq::message_t id, hi;
  (void)router.recv(id);
  (void)router.recv(hi);
  std::vector<std::vector<char>> out;
  for (auto s : out_sizes) out.emplace_back(s, 1);
  std::vector<double> us;
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = Clock::now();
    router.send(zmq::message_t(id.data(), id.size()), zmq::send_flags::sndmore);
    for (std::size_t i = 0; i < out.size(); ++i)
      router.send(zmq::message_t(out[i].data(), out[i].size(), keep, nullptr),
                  i + 1 < out.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    std::vector<zmq::message_t> in;
    do {
      in.emplace_back();
      (void)router.recv(in.back());
    } while (router.get(zmq::sockopt::rcvmore));
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  solver.join();
  return median(std::vector<double>(us.begin() + rounds / 10, us.end()));
}

} // namespace

int main(int argc, char** argv) {
  std::size_t n = 7317;
  int rounds = 400;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      rounds = 50;
    } else if (a == "--particles" && i + 1 < argc) {
      n = std::size_t(hf::bench::count_argument("protocol_bench", "--particles", argv[++i], 1));
    } else if (a == "--rounds" && i + 1 < argc) {
      rounds = hf::bench::count_argument("protocol_bench", "--rounds", argv[++i], 5);
    } else if (a == "--help") {
      std::printf("usage: protocol_bench [--quick] [--particles N] [--rounds R]\n");
      return 0;
    } else {
      std::fprintf(stderr, "protocol_bench: unknown argument '%s' (try --help)\n", argv[i]);
      return 2;
    }
  }
  const std::size_t bytes_out = n * (4 + 16 + 16 + 8), bytes_back = n * (4 + 16 + 8);
  for (const std::string transport : {"ipc", "tcp"}) {
    const std::string ep = transport == "ipc"
                               ? "ipc:///tmp/hf_protocol_bench_" + std::to_string(::getpid())
                               : "tcp://127.0.0.1:0";
    // Interleave the two measurements so that machine load affects both alike.
    std::vector<double> ours, bare;
    for (int rep = 0; rep < 5; ++rep) {
      ours.push_back(protocol_round_trip_us(ep, n, rounds / 5 + 10));
      bare.push_back(bare_round_trip_us(ep, n, rounds / 5 + 10));
    }
    const double m = median(ours), b = median(bare);
    std::printf(
        "{\"transport\": \"%s\", \"particles\": %zu, \"bytes_out\": %zu, \"bytes_back\": %zu, "
        "\"median_us\": %.1f, \"bare_zmq_median_us\": %.1f, \"ratio\": %.3f}\n",
        transport.c_str(), n, bytes_out, bytes_back, m, b, m / b);
  }
  return 0;
}
