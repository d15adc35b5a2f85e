// The split the link and bulk passes share their work by: every item exactly once, whatever the
// number of threads, each segment taken as its owner's prefix and a helper's suffix, and a thread
// that starts late left with less.
#include "hf/lbm/two_ended_split.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

namespace {

using hf::lbm::even_segments;
using hf::lbm::TwoEndedSplit;

// Runs `split` on `threads` threads; taker[i] is the thread that took item i (-1: none, -2: more
// than one). The threads wait for each other before they start, so that they overlap.
std::vector<int> run_split(TwoEndedSplit& split, std::int32_t n, int threads, int& extras) {
  std::vector<std::atomic<int>> taker(static_cast<std::size_t>(n));
  for (auto& t : taker) t = -1;
  std::atomic<int> extra_count{0}, ready{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      ++ready;
      while (ready.load() < threads) std::this_thread::yield();
      split.run(
          [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t i = b; i < e; ++i) {
              int none = -1;
              if (!taker[static_cast<std::size_t>(i)].compare_exchange_strong(none, t))
                taker[static_cast<std::size_t>(i)] = -2;
              // A little work, so that the threads' claims interleave.
              volatile double x = 0;
              for (int k = 0; k < 200; ++k) x = x + k;
            }
          },
          [&] { ++extra_count; });
    });
  for (auto& th : pool) th.join();
  extras = extra_count;
  std::vector<int> out;
  for (auto& t : taker) out.push_back(t);
  return out;
}

TEST(TwoEndedSplit, EveryItemOnceOnAnyNumberOfThreads) {
  for (std::int32_t n : {0, 1, 7, 1000}) {
    for (int segments : {1, 2, 3}) {
      for (int threads : {1, 2, 3, 5}) {
        for (bool with_extra : {false, true}) {
          SCOPED_TRACE("n " + std::to_string(n) + ", segments " + std::to_string(segments) +
                       ", threads " + std::to_string(threads) +
                       (with_extra ? ", with the extra task" : ""));
          TwoEndedSplit split(even_segments(n, segments), 4, with_extra);
          int extras = 0;
          const std::vector<int> taker = run_split(split, n, threads, extras);
          for (std::int32_t i = 0; i < n; ++i) ASSERT_GE(taker[std::size_t(i)], 0) << "item " << i;
          EXPECT_EQ(extras, with_extra ? 1 : 0);
        }
      }
    }
  }
}

TEST(TwoEndedSplit, EachSegmentIsAPrefixAndASuffix) {
  // Two threads on two segments of 4000 items: whoever owns a segment takes it from below, a
  // helper from above, so along a segment the taker changes at most once.
  const std::int32_t n = 8000;
  const std::vector<std::int32_t> bounds = even_segments(n, 2);
  for (int repeat = 0; repeat < 5; ++repeat) {
    TwoEndedSplit split(bounds, 4);
    int extras = 0;
    const std::vector<int> taker = run_split(split, n, 2, extras);
    for (std::size_t s = 0; s + 1 < bounds.size(); ++s) {
      int changes = 0;
      for (std::int32_t i = bounds[s] + 1; i < bounds[s + 1]; ++i)
        changes += taker[std::size_t(i)] != taker[std::size_t(i) - 1];
      EXPECT_LE(changes, 1) << "segment " << s;
      EXPECT_GE(taker[std::size_t(bounds[s])], 0);
    }
  }
}

TEST(TwoEndedSplit, AThreadDoneEarlyHelpsAnother) {
  // Items of the first segment cost nothing, those of the second 1 ms each: whoever takes the
  // first is done at once and then takes the second's items from the top.
  const std::int32_t n = 200;
  const std::vector<std::int32_t> bounds = even_segments(n, 2);
  TwoEndedSplit split(bounds, 4);
  std::vector<std::atomic<int>> taker(static_cast<std::size_t>(n));
  std::atomic<int> ready{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < 2; ++t)
    pool.emplace_back([&, t] {
      ++ready;
      while (ready.load() < 2) std::this_thread::yield();
      split.run([&](std::int64_t b, std::int64_t e) {
        for (std::int64_t i = b; i < e; ++i) {
          taker[static_cast<std::size_t>(i)] = t;
          if (i >= bounds[1]) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
      });
    });
  for (auto& th : pool) th.join();
  int changes = 0;
  for (std::int32_t i = bounds[1] + 1; i < n; ++i)
    changes += taker[std::size_t(i)].load() != taker[std::size_t(i) - 1].load();
  EXPECT_EQ(changes, 1);
  EXPECT_NE(taker[std::size_t(bounds[1])].load(), taker[std::size_t(n) - 1].load());
}

TEST(TwoEndedSplit, AThreadThatStartsLateTakesWhatIsLeft) {
  // The second thread starts only once the first has returned: the first has done both segments
  // and the extra task, that one just before the last segment's items, and the second finds
  // nothing.
  const std::int32_t n = 500;
  const std::vector<std::int32_t> bounds = even_segments(n, 2);
  TwoEndedSplit split(bounds, 4, true);
  std::vector<int> count(2, 0);
  int extras = 0, done_before_extra = -1;
  for (int t = 0; t < 2; ++t)
    split.run([&](std::int64_t b, std::int64_t e) { count[std::size_t(t)] += int(e - b); },
              [&] {
                ++extras;
                done_before_extra = count[0];
              });
  EXPECT_EQ(count[0], n);
  EXPECT_EQ(count[1], 0);
  EXPECT_EQ(extras, 1);
  EXPECT_EQ(done_before_extra, bounds[1]);
}

} // namespace
