// A fixed-size, zero-initialised array aligned to a cache line, for the population arrays.
#pragma once
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

#include <sys/mman.h>

namespace hf::lbm {

template <typename T> class AlignedBuffer {
public:
  static constexpr std::size_t alignment = 64;
  static constexpr std::size_t huge_page = std::size_t(2) << 20;

  AlignedBuffer() = default;
  // huge_pages: a buffer of a huge page (2 MiB) or more starts on one and asks the kernel to back
  // it with huge pages (transparent huge pages on request; where the kernel offers none, nothing
  // changes but speed). With small pages a 1024^2 lattice spans some 20 000 of them, far more
  // than the TLB holds, and the disc link pass reads its lines scattered.
  explicit AlignedBuffer(std::size_t n, bool huge_pages = false) : size_(n) {
    const bool huge = huge_pages && n * sizeof(T) >= huge_page;
    const std::size_t align = huge ? huge_page : alignment;
    const std::size_t bytes = (n * sizeof(T) + align - 1) / align * align;
    void* p = std::aligned_alloc(align, bytes == 0 ? align : bytes);
    if (p == nullptr) throw std::bad_alloc();
    if (huge) madvise(p, bytes, MADV_HUGEPAGE); // a hint: refused, the pages stay small
    data_.reset(static_cast<T*>(p));
    for (std::size_t i = 0; i < n; ++i) data_[i] = T(0);
  }

  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T[], Free> data_;
  std::size_t size_ = 0;
};

} // namespace hf::lbm
