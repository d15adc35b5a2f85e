// Buffers for outgoing array frames, recycled. A fresh allocation of a few hundred KB per message
// comes back from the allocator as new pages every time (glibc returns large blocks to the system),
// and their page faults cost more than the copy itself; recycled buffers stay warm.
#pragma once
#include <cstddef>
#include <zmq.hpp>

namespace hf::cp {

// A frame holding a copy of `size` bytes at `data`; its buffer returns to the pool when ZeroMQ is
// done with it (possibly on its I/O thread).
zmq::message_t pooled_frame(const void* data, std::size_t size);

} // namespace hf::cp
