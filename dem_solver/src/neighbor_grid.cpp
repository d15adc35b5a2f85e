#include "hf/dem/neighbor_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace hf::dem {

void find_close_pairs(const Particles& p, double margin, double margin_rel,
                      std::vector<std::uint64_t>& keys) {
  keys.clear();
  const std::size_t n = p.size();
  if (n < 2) return;
  const auto [xmin_it, xmax_it] = std::minmax_element(p.x.begin(), p.x.end());
  const auto [ymin_it, ymax_it] = std::minmax_element(p.y.begin(), p.y.end());
  const double xmin = *xmin_it, ymin = *ymin_it;
  const double width = *xmax_it - xmin, height = *ymax_it - ymin;
  // Cells of about a mean diameter: small discs then scan a 2x2 block, large discs a wider one.
  const double mean_r = std::accumulate(p.r.begin(), p.r.end(), 0.0) / static_cast<double>(n);
  double h = 2.0 * mean_r + margin;
  // Keep the cell count near n, whatever the spread of the discs (a disc flown far away included).
  h = std::max({h, std::sqrt(width * height / static_cast<double>(4 * n)),
                (width + height) / static_cast<double>(4 * n)});
  const long ncx = static_cast<long>(width / h) + 1, ncy = static_cast<long>(height / h) + 1;
  const double inv_h = 1.0 / h;

  std::vector<std::uint32_t> cell_of(n);
  std::vector<std::uint32_t> start(static_cast<std::size_t>(ncx * ncy) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const long cx = static_cast<long>((p.x[i] - xmin) * inv_h);
    const long cy = static_cast<long>((p.y[i] - ymin) * inv_h);
    cell_of[i] = static_cast<std::uint32_t>(cy * ncx + cx);
    ++start[cell_of[i] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  // Binned copies so that a cell's discs are contiguous in memory.
  std::vector<double> bx(n), by(n), br(n);
  std::vector<std::uint32_t> bi(n);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t s = fill[cell_of[i]]++;
      bx[s] = p.x[i];
      by[s] = p.y[i];
      br[s] = p.r[i];
      bi[s] = static_cast<std::uint32_t>(i);
    }
  }

  for (std::size_t i = 0; i < n; ++i) {
    const double xi = p.x[i], yi = p.y[i], ri = p.r[i];
    const double reach = 2.0 * ri + margin + margin_rel * ri;
    const long cx0 = std::max(0L, static_cast<long>((xi - reach - xmin) * inv_h));
    const long cx1 = std::min(ncx - 1, static_cast<long>((xi + reach - xmin) * inv_h));
    const long cy0 = std::max(0L, static_cast<long>((yi - reach - ymin) * inv_h));
    const long cy1 = std::min(ncy - 1, static_cast<long>((yi + reach - ymin) * inv_h));
    const auto ui = static_cast<std::uint32_t>(i);
    for (long cy = cy0; cy <= cy1; ++cy) {
      const std::uint32_t s0 = start[static_cast<std::size_t>(cy * ncx + cx0)];
      const std::uint32_t s1 = start[static_cast<std::size_t>(cy * ncx + cx1) + 1];
      for (std::uint32_t s = s0; s < s1; ++s) {
        const double rj = br[s];
        const std::uint32_t j = bi[s];
        // The pair belongs to its larger disc (ties by index), so it is found once.
        if (rj > ri || (rj == ri && j >= ui)) continue;
        const double cut = ri + rj + margin + margin_rel * rj;
        const double dx = bx[s] - xi, dy = by[s] - yi;
        if (dx * dx + dy * dy < cut * cut)
          keys.push_back(j < ui ? pair_key(j, ui) : pair_key(ui, j));
      }
    }
  }
  std::sort(keys.begin(), keys.end());
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_within_gap(const Particles& p,
                                                                      double gap_tolerance) {
  std::vector<std::uint64_t> keys;
  find_close_pairs(p, 0.0, gap_tolerance, keys);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  out.reserve(keys.size());
  for (std::uint64_t k : keys)
    out.emplace_back(static_cast<std::uint32_t>(k >> 32), static_cast<std::uint32_t>(k));
  return out;
}

} // namespace hf::dem
