#include "hf/cp/frame_pool.hpp"
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <vector>

namespace hf::cp {
namespace {

// Frames smaller than this are cheap to allocate; the pool keeps at most kMaxKept bytes.
constexpr std::size_t kMinPooled = std::size_t(32) << 10;
constexpr std::size_t kMaxKept = std::size_t(256) << 20;
// The buffer's size class sits in front of the data, which stays 64-byte aligned.
constexpr std::size_t kPrefix = 64;
constexpr int kClasses = 40;

struct Pool {
  std::mutex mutex;
  std::vector<void*> free[kClasses];
  std::size_t kept = 0;
};

// Never destroyed: ZeroMQ's I/O thread may release a frame while the process exits.
Pool& pool() {
  static Pool* p = new Pool;
  return *p;
}

int size_class(std::size_t size) {
  int c = 0;
  while ((std::size_t(1) << c) < size) ++c;
  return c;
}

void give_back(void* data, void*) {
  void* block = static_cast<char*>(data) - kPrefix;
  int c;
  std::memcpy(&c, block, sizeof c);
  Pool& p = pool();
  std::lock_guard<std::mutex> lock(p.mutex);
  if (p.kept + (std::size_t(1) << c) > kMaxKept) {
    std::free(block);
    return;
  }
  p.kept += std::size_t(1) << c;
  p.free[c].push_back(block);
}

void* take(int c) {
  Pool& p = pool();
  {
    std::lock_guard<std::mutex> lock(p.mutex);
    if (!p.free[c].empty()) {
      void* block = p.free[c].back();
      p.free[c].pop_back();
      p.kept -= std::size_t(1) << c;
      return block;
    }
  }
  void* block = std::aligned_alloc(kPrefix, kPrefix + (std::size_t(1) << c));
  if (!block) throw std::bad_alloc();
  std::memcpy(block, &c, sizeof c);
  return block;
}

} // namespace

zmq::message_t pooled_frame(const void* data, std::size_t size) {
  if (size < kMinPooled) return zmq::message_t(data, size);
  const int c = size_class(size);
  if (c >= kClasses) return zmq::message_t(data, size);
  char* payload = static_cast<char*>(take(c)) + kPrefix;
  std::memcpy(payload, data, size);
  return zmq::message_t(payload, size, give_back, nullptr);
}

} // namespace hf::cp
