// Neighbour search by a uniform cell grid, efficient for polydisperse discs: each pair is found
// once, by its larger disc, which searches only as far as twice its own radius plus the margin, so
// small discs look at a few cells and large ones are few.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "hf/dem/particles.hpp"

namespace hf::dem {

inline std::uint64_t pair_key(std::uint32_t i, std::uint32_t j) {
  return (static_cast<std::uint64_t>(i) << 32) | j;
}

// Sorted keys (i << 32 | j, i < j) of the pairs with centre distance below
// r_i + r_j + margin + margin_rel min(r_i, r_j).
void find_close_pairs(const Particles& p, double margin, double margin_rel,
                      std::vector<std::uint64_t>& keys);

// Pairs (i < j) whose gap is below gap_tolerance min(r_i, r_j).
std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_within_gap(const Particles& p,
                                                                      double gap_tolerance);

} // namespace hf::dem
