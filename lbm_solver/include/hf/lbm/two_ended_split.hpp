// Work shared inside a parallel region by threads that may start late, as an OpenMP worker woken
// from a passive wait does (the orchestrator sets that policy; in borehole_small a worker began
// its share of the link pass some 50 us after the master, and of the bulk pass some 45 us, and
// the master then waited as long). The items are cut into segments, one a thread. A thread takes
// the next segment nobody has started and works it upwards, in chunks; once none is left, it
// works the next one downwards from its top, until it meets that segment's owner. So a thread that
// starts late simply does less, each thread walks its own stretch of items and at most the top of
// one other (neighbours in the lattice stay on one thread but where two stretches meet), and any
// number of threads, one too, does every item exactly once.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

namespace hf::lbm {

class TwoEndedSplit {
public:
  // bounds: each segment's first item, then the end of the last; chunks of an eighth of what is
  // left of the segment, min_chunk items (at least one) while that is less, the rest if still
  // less; with_extra: one more task, done first by the thread that takes the last segment.
  TwoEndedSplit(std::vector<std::int32_t> bounds, std::int32_t min_chunk, bool with_extra = false)
      : bounds_(std::move(bounds)), claimed_(bounds_.size() - 1),
        min_chunk_(std::max<std::int32_t>(1, min_chunk)), extra_(with_extra) {}

  // What every thread of the region calls: items(begin, end) for each chunk it takes, and
  // extra() once in all.
  template <typename Items, typename Extra> void run(Items&& items, Extra&& extra) {
    const int segments = static_cast<int>(claimed_.size());
    for (int e = next_.fetch_add(1, std::memory_order_relaxed); e < 2 * segments;
         e = next_.fetch_add(1, std::memory_order_relaxed)) {
      if (extra_ && e == segments - 1) extra();
      walk(e % segments, e >= segments, items);
    }
  }
  template <typename Items> void run(Items&& items) {
    run(items, [] {});
  }

private:
  // Items taken from below (low 32 bits) and from above (high 32 bits); a line each, so that
  // segments' claims do not share one.
  struct alignas(64) Claimed {
    std::atomic<std::uint64_t> counts{0};
  };

  template <typename Items> void walk(int s, bool from_above, Items& items) {
    const std::int64_t first = bounds_[static_cast<std::size_t>(s)];
    const std::int64_t n = bounds_[static_cast<std::size_t>(s) + 1] - first;
    std::atomic<std::uint64_t>& counts = claimed_[static_cast<std::size_t>(s)].counts;
    std::uint64_t c = counts.load(std::memory_order_relaxed);
    for (;;) {
      const auto below = static_cast<std::int64_t>(c & 0xffffffffu);
      const auto above = static_cast<std::int64_t>(c >> 32);
      const std::int64_t left = n - below - above;
      if (left <= 0) return;
      const std::int64_t take = std::min(left, std::max<std::int64_t>(min_chunk_, left / 8));
      const std::uint64_t claim = from_above ? std::uint64_t(take) << 32 : std::uint64_t(take);
      // The items themselves are no atomic's business: the region's closing barrier orders them.
      if (!counts.compare_exchange_weak(c, c + claim, std::memory_order_relaxed)) continue;
      if (from_above)
        items(first + n - above - take, first + n - above);
      else
        items(first + below, first + below + take);
      c = counts.load(std::memory_order_relaxed);
    }
  }

  std::vector<std::int32_t> bounds_;
  std::vector<Claimed> claimed_;
  std::int32_t min_chunk_;
  bool extra_;
  std::atomic<int> next_{0};
};

// `parts` segments of [0, n), as even as whole items allow.
inline std::vector<std::int32_t> even_segments(std::int32_t n, int parts) {
  std::vector<std::int32_t> bounds(static_cast<std::size_t>(parts) + 1);
  for (int s = 0; s <= parts; ++s)
    bounds[static_cast<std::size_t>(s)] = static_cast<std::int32_t>(std::int64_t(n) * s / parts);
  return bounds;
}

} // namespace hf::lbm
