// Neighbour search against brute force on a polydisperse packing (radius ratio 10): the same
// pairs, each once. Exact comparison.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hf/dem/neighbor_grid.hpp"
#include "hf/dem/packing.hpp"

namespace hf::dem {
namespace {

TEST(NeighborGrid, MatchesBruteForce) {
  const Packing pk = generate_packing(borehole_rock_params(15.0, 2.0, 11));
  Particles p = Particles::from_discs(pk.x, pk.y, pk.r, 1.0);
  for (double margin : {0.0, 0.03, 0.3}) {
    std::vector<std::uint64_t> keys;
    find_close_pairs(p, margin, 0.0, keys);
    std::vector<std::uint64_t> brute;
    for (std::uint32_t i = 0; i < p.size(); ++i)
      for (std::uint32_t j = i + 1; j < p.size(); ++j) {
        const double cut = p.r[i] + p.r[j] + margin;
        const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
        if (dx * dx + dy * dy < cut * cut) brute.push_back(pair_key(i, j));
      }
    EXPECT_EQ(keys, brute) << "margin " << margin;
    EXPECT_TRUE(std::adjacent_find(keys.begin(), keys.end()) == keys.end());
  }
}

TEST(NeighborGrid, RelativeGapTolerance) {
  Particles p;
  p.add(0.0, 0.0, 1.0, 1.0);
  p.add(1.1 + 0.009, 0.0, 0.1, 1.0); // gap 0.009 = 0.09 of the smaller radius
  p.add(5.0, 0.0, 1.0, 1.0);
  EXPECT_EQ(pairs_within_gap(p, 0.1).size(), 1u);
  EXPECT_EQ(pairs_within_gap(p, 0.08).size(), 0u);
}

} // namespace
} // namespace hf::dem
