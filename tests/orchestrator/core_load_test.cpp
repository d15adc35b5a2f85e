// least_busy_first: the cores ranked by how busy /proc/stat says they were.
#include "core_load.hpp"

#include <gtest/gtest.h>

#include <sstream>

using hf::orch::least_busy_first;
using hf::orch::read_core_ticks;

namespace {
std::map<int, hf::orch::CoreTicks> ticks(const char* text) {
  std::istringstream in(text);
  return read_core_ticks(in);
}
} // namespace

TEST(CoreLoad, ReadsEachCoresLineAndSkipsTheSum) {
  const auto t = ticks("cpu  9 9 9 9 9 9 9 9 0 0\n"
                       "cpu0 10 1 2 100 4 1 1 2 0 0\n"
                       "cpu3 5 0 0 50\n" // an old kernel's four fields
                       "intr 12345\n");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.at(0).busy, 10 + 1 + 2 + 1 + 1 + 2);
  EXPECT_EQ(t.at(0).total, 17 + 100 + 4);
  EXPECT_EQ(t.at(3).busy, 5);
  EXPECT_EQ(t.at(3).total, 55);
}

TEST(CoreLoad, TheLeastBusyComeFirstAndTiesKeepTheirOrder) {
  const auto before = ticks("cpu0 0 0 0 0\ncpu1 0 0 0 0\ncpu2 0 0 0 0\ncpu3 0 0 0 0\n");
  // Over 100 ticks each: core 0 90 % busy, 1 and 3 idle, 2 half busy.
  const auto after = ticks("cpu0 90 0 0 10\ncpu1 0 0 0 100\ncpu2 50 0 0 50\ncpu3 0 0 0 100\n");
  EXPECT_EQ(least_busy_first({0, 1, 2, 3}, before, after), std::vector<int>({1, 3, 2, 0}));
  EXPECT_EQ(least_busy_first({3, 1}, before, after), std::vector<int>({3, 1}));
  EXPECT_EQ(least_busy_first({5, 0}, before, after), std::vector<int>({5, 0})); // 5 unknown: idle
}
