// Where a disc link crosses the wall, shared by the link builder and the link pass (which derives
// it and the weights of link_weights.hpp each step, so a moving disc's links need no separate
// update pass and a link record stays small).
#pragma once
#include "hf/lbm/d2q9.hpp"
#include "hf/lbm/link_weights.hpp"

#include <algorithm>
#include <cmath>

namespace hf::lbm {

// Wall fraction delta along link a from a fluid node at offset (fx, fy) from the centre (the seed's
// Eq. 4): the root in [0, 1] of |x_f + t e_a - x_c| = r, the near root outside a disc, the far one
// inside an inverse disc.
inline double wall_fraction(double fx, double fy, int a, double r, bool inverse) {
  using namespace d2q9;
  const double aa = ex[a] * ex[a] + ey[a] * ey[a];
  const double bb = 2.0 * (ex[a] * fx + ey[a] * fy);
  const double cc = fx * fx + fy * fy - r * r;
  const double root = std::sqrt(std::max(0.0, bb * bb - 4.0 * aa * cc));
  // 2 aa is 2 or 4: multiplying by its reciprocal is exact and spares two divisions per link.
  const double half_inv_aa = aa == 1.0 ? 0.5 : 0.25;
  const double t = inverse ? (-bb + root) * half_inv_aa : (-bb - root) * half_inv_aa;
  return std::min(1.0, std::max(0.0, t));
}

} // namespace hf::lbm
