// The population buffers: aligned and zeroed whether or not they ask for huge pages.
#include "hf/lbm/aligned_buffer.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace {

using hf::lbm::AlignedBuffer;

template <typename T>
void expect_aligned_zeros(const AlignedBuffer<T>& b, std::size_t n, std::size_t align) {
  ASSERT_EQ(b.size(), n);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % align, 0u);
  std::size_t nonzero = 0;
  for (std::size_t i = 0; i < n; ++i) nonzero += b[i] != T(0);
  EXPECT_EQ(nonzero, 0u);
}

TEST(AlignedBuffer, SmallBuffersStartOnACacheLine) {
  for (bool huge : {false, true}) {
    const AlignedBuffer<double> b(1000, huge);
    expect_aligned_zeros(b, 1000, AlignedBuffer<double>::alignment);
  }
}

TEST(AlignedBuffer, AHugePageBufferStartsOnAHugePage) {
  // Three huge pages and a bit: the size is rounded up to whole huge pages for the allocation.
  const std::size_t n = 3 * AlignedBuffer<float>::huge_page / sizeof(float) + 5;
  const AlignedBuffer<float> b(n, true);
  expect_aligned_zeros(b, n, AlignedBuffer<float>::huge_page);
  const AlignedBuffer<float> small(n, false);
  expect_aligned_zeros(small, n, AlignedBuffer<float>::alignment);
}

} // namespace
