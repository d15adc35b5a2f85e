// Disc geometry on the lattice: painting discs onto nodes, nodes that change side as a disc
// moves, the boundary links of discs and of the solid mask, and the per-row runs of fluid nodes.
#include "hf/lbm/lattice.hpp"

#include "link_geometry.hpp"

#include "hf/errors.hpp"
#include "hf/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hf::lbm {

namespace {

constexpr auto fluid = static_cast<std::uint8_t>(NodeKind::Fluid);
constexpr auto wall = static_cast<std::uint8_t>(NodeKind::Wall);
constexpr auto particle = static_cast<std::uint8_t>(NodeKind::Particle);
constexpr auto closed = static_cast<std::uint8_t>(NodeKind::ClosedPore);

// Index range [lo, hi] of the one period of an axis nearest to centre c (nodes at k + 1/2), or
// the domain itself when the axis is not periodic.
void axis_window(double c, int n, bool periodic, int& lo, int& hi) {
  if (periodic) {
    lo = static_cast<int>(std::ceil(c - 0.5 * n - 0.5));
    hi = lo + n - 1;
  } else {
    lo = 0;
    hi = n - 1;
  }
}

} // namespace

template <typename T>
template <typename Fn>
void Lattice<T>::for_band(int k, double r_in, double r_out, Fn&& fn) const {
  const double x = px_[k], y = py_[k];
  int i_min, i_max, j_min, j_max;
  axis_window(x, nx_, periodic_x(), i_min, i_max);
  axis_window(y, ny_, periodic_y(), j_min, j_max);
  const int j_lo = std::max(j_min, static_cast<int>(std::floor(y - r_out - 0.5)));
  const int j_hi = std::min(j_max, static_cast<int>(std::ceil(y + r_out - 0.5)));
  for (int j = j_lo; j <= j_hi; ++j) {
    const double dy = j + 0.5 - y;
    if (dy * dy > r_out * r_out) continue;
    const double half_out = std::sqrt(r_out * r_out - dy * dy);
    const int i_lo = std::max(i_min, static_cast<int>(std::ceil(x - half_out - 0.5)));
    const int i_hi = std::min(i_max, static_cast<int>(std::floor(x + half_out - 0.5)));
    // Nodes deeper than r_in cannot change side or touch a link: skip the interior interval.
    int skip_lo = i_hi + 1, skip_hi = i_hi;
    if (r_in > 0.0 && dy * dy < r_in * r_in) {
      const double half_in = std::sqrt(r_in * r_in - dy * dy);
      skip_lo = static_cast<int>(std::floor(x - half_in - 0.5)) + 1;
      skip_hi = static_cast<int>(std::ceil(x + half_in - 0.5)) - 1;
    }
    const int jw = periodic_y() ? (j % ny_ + ny_) % ny_ : j;
    const int shift = periodic_x() ? ((i_lo % nx_ + nx_) % nx_) - i_lo : 0;
    for (int i = i_lo; i <= i_hi; ++i) {
      if (i == skip_lo && skip_hi >= skip_lo) {
        i = skip_hi;
        continue;
      }
      int iw = i + shift; // the window spans one period, so one wrap at most
      if (iw >= nx_) iw -= nx_;
      fn(i, j, index(iw, jw));
    }
  }
}

template <typename T> void Lattice<T>::move_discs() {
  bool moved = false;
  for (int k = 0; k < disc_count(); ++k) {
    if (!pmoving_[k] || (pvx_[k] == 0.0 && pvy_[k] == 0.0)) continue;
    px_[k] += pvx_[k];
    py_[k] += pvy_[k];
    displace_pores(k, pvx_[k], pvy_[k]);
    if (periodic_x()) px_[k] -= nx_ * std::floor(px_[k] / nx_);
    if (periodic_y()) py_[k] -= ny_ * std::floor(py_[k] / ny_);
    if (px_[k] < 0.0 || px_[k] > nx_ || py_[k] < 0.0 || py_[k] > ny_)
      throw RunError("lbm: disc " + std::to_string(k) + " left the lattice at step " +
                     std::to_string(step_) + " (centre " + number_text(px_[k]) + ", " +
                     number_text(py_[k]) + " in lattice units, speed " +
                     number_text(std::hypot(pvx_[k], pvy_[k])) +
                     " nodes per step): it moves too fast for the lattice or went through a wall; "
                     "lower the particle's speed or the DEM time step");
    travel(k, std::sqrt(pvx_[k] * pvx_[k] + pvy_[k] * pvy_[k]));
    moved = true;
  }
  if (moved || !released_.empty() || !changed_.empty()) settle_released(true);
}

// Disc k's surface has moved `distance` more: no node can change side until it has travelled as
// far as the nearest node was at the last paint, and then only nodes within the distance
// travelled since can have.
template <typename T> void Lattice<T>::travel(int k, double distance) {
  ptravel_[k] += distance;
  if (ptravel_[k] >= pslack_[k]) paint_disc(k, ptravel_[k] + repaint_spare, true);
}

template <typename T> void Lattice<T>::paint_disc(int k, double margin, bool account) {
  const double r = pr_[k];
  const bool inverse = pinverse_[k];
  double slack = margin;
  for_band(k, r - margin, r + margin, [&](int i, int j, std::size_t node) {
    if (kind_[node] == wall) return;
    const double rx = i + 0.5 - px_[k], ry = j + 0.5 - py_[k];
    const double d2 = rx * rx + ry * ry;
    slack = std::min(slack, std::abs(std::sqrt(d2) - r));
    const bool inside = inverse ? d2 > r * r : d2 < r * r;
    std::int32_t& owner = owner_[node];
    if (owner == k && !inside) {
      owner = -1;
      released_.emplace_back(static_cast<std::int32_t>(node), k);
    } else if (owner == -1 && inside) {
      changed_.push_back(static_cast<std::int32_t>(node));
      if (kind_[node] == fluid && account) {
        // A covered node hands its fluid momentum to the disc (Lallemand & Luo 2003).
        double rho, ux, uy;
        node_moments(node, rho, ux, uy);
        fx_sum_[k] += rho * ux;
        fy_sum_[k] += rho * uy;
        pfelt_[k] = 1;
        t_sum_[k] += rx * rho * uy - ry * rho * ux;
      }
      kind_[node] = particle;
      owner = k;
      row_dirty_[static_cast<std::size_t>(row(node))] = 1;
    }
  });
  // No node can change side until the surface has travelled as far as the nearest node.
  pslack_[k] = slack;
  ptravel_[k] = 0.0;
}

template <typename T> bool Lattice<T>::covers(int m, std::size_t node) const {
  const int i = column(node), j = row(node);
  double rx = i + 0.5 - px_[m], ry = j + 0.5 - py_[m];
  if (periodic_x()) rx -= nx_ * std::round(rx / nx_);
  if (periodic_y()) ry -= ny_ * std::round(ry / ny_);
  const double d2 = rx * rx + ry * ry, r2 = pr_[m] * pr_[m];
  return pinverse_[m] ? d2 > r2 : d2 < r2;
}

namespace {

// Cells of size `cell` along one axis touched by [lo, hi], wrapped on a periodic axis of length n.
void axis_cells(double lo, double hi, int n, bool periodic, int cell, std::vector<int>& out) {
  out.clear();
  const int cells = (n + cell - 1) / cell;
  for (double x = lo;; x = std::min(hi, x + cell)) {
    double w = periodic ? x - n * std::floor(x / n) : std::min(std::max(x, 0.0), n - 1.0);
    const int c = std::min(cells - 1, static_cast<int>(w / cell));
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
    if (x >= hi) break;
  }
}

} // namespace

template <typename T> void Lattice<T>::build_bins(double margin) {
  const int cx = (nx_ + bin_size - 1) / bin_size, cy = (ny_ + bin_size - 1) / bin_size;
  const std::size_t cells = static_cast<std::size_t>(cx) * cy;
  if (bins_.size() != cells) bins_.resize(cells);
  for (std::vector<int>& bin : bins_) bin.clear(); // keep the capacity from step to step
  inverse_discs_.clear();
  std::vector<int> xs, ys;
  for (int m = 0; m < disc_count(); ++m) {
    if (pinverse_[m]) {
      inverse_discs_.push_back(m);
      continue;
    }
    const double reach = pr_[m] + margin;
    axis_cells(px_[m] - reach, px_[m] + reach, nx_, periodic_x(), bin_size, xs);
    axis_cells(py_[m] - reach, py_[m] + reach, ny_, periodic_y(), bin_size, ys);
    for (const int bj : ys)
      for (const int bi : xs) bins_[static_cast<std::size_t>(bj) * cx + bi].push_back(m);
  }
}

// The bins with every disc's surface and three nodes round it, which is what settle_released
// asks of them (the discs that cover a node, or whose surface is within three nodes of it). They
// are built with bin_slack more, and again only once a disc has moved that far or changed its
// radius, or discs came: a bin then holds a few discs too many, which the callers' own test
// leaves out, in the same order. Built every time, they cost borehole_small about 30 us a step.
template <typename T> void Lattice<T>::refresh_bins() {
  const int nd = disc_count();
  bool stale = bin_at_.size() != static_cast<std::size_t>(nd);
  for (int m = 0; m < nd && !stale; ++m) {
    const std::array<double, 3>& at = bin_at_[static_cast<std::size_t>(m)];
    double dx = px_[m] - at[0], dy = py_[m] - at[1];
    if (periodic_x()) dx -= nx_ * std::round(dx / nx_);
    if (periodic_y()) dy -= ny_ * std::round(dy / ny_);
    stale = !(std::abs(dx) <= bin_slack && std::abs(dy) <= bin_slack) || pr_[m] != at[2];
  }
  if (!stale) return;
  build_bins(3.0 + bin_slack);
  bin_at_.resize(static_cast<std::size_t>(nd));
  for (int m = 0; m < nd; ++m) bin_at_[static_cast<std::size_t>(m)] = {px_[m], py_[m], pr_[m]};
}

template <typename T> const std::vector<int>& Lattice<T>::bin_of(std::size_t node) const {
  const int i = column(node), j = row(node);
  const int cx = (nx_ + bin_size - 1) / bin_size;
  return bins_[static_cast<std::size_t>(j / bin_size) * cx + i / bin_size];
}

template <typename T> double Lattice<T>::surface_distance(int m, std::size_t node) const {
  const int i = column(node), j = row(node);
  double rx = i + 0.5 - px_[m], ry = j + 0.5 - py_[m];
  if (periodic_x()) rx -= nx_ * std::round(rx / nx_);
  if (periodic_y()) ry -= ny_ * std::round(ry / ny_);
  return std::abs(std::sqrt(rx * rx + ry * ry) - pr_[m]);
}

template <typename T> void Lattice<T>::reclaim_overlapped() {
  // A node that one disc released may still lie inside another (overlapping discs).
  for (const auto& [node32, former] : released_) {
    const auto node = static_cast<std::size_t>(node32);
    if (owner_[node] != -1) continue;
    for (const int m : bin_of(node))
      if (m != former && covers(m, node)) {
        owner_[node] = m;
        break;
      }
    for (const int m : inverse_discs_)
      if (owner_[node] == -1 && m != former && covers(m, node)) owner_[node] = m;
  }
}

template <typename T> void Lattice<T>::mark_links_near_changes() {
  // A node that changed side invalidates the links of every disc whose surface is within reach
  // of it (its own disc, and neighbours whose x_f or x_ff it was).
  if (changed_.empty()) return;
  if (disc_count() == 1) {
    pdirty_[0] = 1;
  } else {
    for (const std::int32_t node : changed_) {
      for (const int m : bin_of(static_cast<std::size_t>(node)))
        if (surface_distance(m, static_cast<std::size_t>(node)) < 3.0) pdirty_[m] = 1;
      for (const int m : inverse_discs_)
        if (surface_distance(m, static_cast<std::size_t>(node)) < 3.0) pdirty_[m] = 1;
    }
  }
  changed_.clear();
}

template <typename T> void Lattice<T>::settle_released(bool account) {
  using namespace d2q9;
  if (released_.empty() && changed_.empty()) return;
  if (disc_count() > 1) refresh_bins();
  if (disc_count() > 1) reclaim_overlapped();
  std::vector<double> rho_new(released_.size(), params_.rho0);
  std::vector<std::int32_t> fresh;
  for (std::size_t r = 0; r < released_.size(); ++r) {
    const std::size_t node = static_cast<std::size_t>(released_[r].first);
    if (owner_[node] != -1) continue;
    double sum = 0.0;
    int count = 0;
    for (int a = 1; a < q; ++a) {
      const std::size_t nb = node + ey[a] * stride_ + ex[a];
      if (kind_[nb] != fluid) continue;
      double rho, ux, uy;
      node_moments(nb, rho, ux, uy);
      sum += rho;
      ++count;
    }
    if (count > 0) rho_new[r] = sum / count;
  }
  for (std::size_t r = 0; r < released_.size(); ++r) {
    const std::size_t node = static_cast<std::size_t>(released_[r].first);
    changed_.push_back(released_[r].first);
    if (owner_[node] != -1) continue;
    const int k = released_[r].second;
    // A new fluid node starts at equilibrium with the disc's surface velocity and the mean density
    // of its fluid neighbours (Aidun, Lu & Ding 1998); the disc pays for that momentum.
    const int i = column(node), j = row(node);
    double rx = i + 0.5 - px_[k], ry = j + 0.5 - py_[k];
    if (periodic_x()) rx -= nx_ * std::round(rx / nx_);
    if (periodic_y()) ry -= ny_ * std::round(ry / ny_);
    const double ux = pvx_[k] - pomega_[k] * ry, uy = pvy_[k] + pomega_[k] * rx;
    const double rho = rho_new[r];
    for (int a = 0; a < q; ++a) f(a)[node] = equilibrium<T>(a, T(rho), T(ux), T(uy));
    density_[node] = T(rho);
    if (account) {
      fx_sum_[k] -= rho * ux;
      fy_sum_[k] -= rho * uy;
      pfelt_[k] = 1;
      t_sum_[k] -= rx * rho * uy - ry * rho * ux;
    }
    // With closed pores in use a fresh node comes in closed and opens only beside moving fluid.
    kind_[node] = pores_found_ ? static_cast<std::uint8_t>(NodeKind::ClosedPore) : fluid;
    if (pores_found_) {
      fresh.push_back(static_cast<std::int32_t>(node));
      pore_of_[node] = -1;
    }
    row_dirty_[static_cast<std::size_t>(j)] = 1;
  }
  released_.clear();
  if (!fresh.empty()) {
    std::sort(fresh.begin(), fresh.end());
    open_pores(fresh);
  }
  mark_links_near_changes();
}

template <typename T> void Lattice<T>::build_links(int k) {
  using namespace d2q9;
  std::vector<Link>& links = links_[k];
  links.clear();
  const double r = pr_[k];
  const bool inverse = pinverse_[k];
  bx_[k] = px_[k];
  by_[k] = py_[k];
  // Away from the domain edges neighbours are plain index offsets; near them they wrap.
  const double reach = r + 4.0;
  const bool interior = !inverse && px_[k] - reach > 0 && px_[k] + reach < nx_ &&
                        py_[k] - reach > 0 && py_[k] + reach < ny_;
  std::ptrdiff_t offset[q];
  for (int a = 0; a < q; ++a) offset[a] = ey[a] * static_cast<std::ptrdiff_t>(stride_) + ex[a];
  std::vector<PoreFace>& faces = pore_faces_[k];
  faces.clear();
  for_band(k, r - 2.0, r + 2.0, [&](int i, int j, std::size_t node) {
    if (kind_[node] == closed) {
      add_pore_face(k, i, j, node);
      return;
    }
    if (kind_[node] != fluid) return;
    const double fx = i + 0.5 - px_[k], fy = j + 0.5 - py_[k];
    for (int a = 1; a < q; ++a) {
      const std::size_t nb = interior ? node + offset[a] : wrapped(i + ex[a], j + ey[a]);
      if (owner_[nb] != k) continue;
      const std::size_t far = interior ? node - offset[a] : wrapped(i - ex[a], j - ey[a]);
      const bool yu = params_.interpolated_walls && kind_[far] == fluid;
      Link link{};
      link.node = static_cast<std::int32_t>(node);
      link.target = static_cast<std::int32_t>(nb);
      link.far = static_cast<std::int32_t>(yu ? far : node);
      link.dir = static_cast<std::uint8_t>(a);
      link.interpolated = yu ? 1 : 0;
      link.ox = fx;
      link.oy = fy;
      link.delta = wall_fraction(fx, fy, a, r, inverse);
      links.push_back(link);
    }
  });
}

template <typename T> void Lattice<T>::build_mask_links() {
  using namespace d2q9;
  mask_links_.node.clear();
  mask_links_.target.clear();
  mask_links_.dir.clear();
  // Every node that is or may become fluid, so a node a disc uncovers finds its mask links.
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const std::size_t node = index(i, j);
      if (kind_[node] == wall) continue;
      for (int a = 1; a < q; ++a) {
        int ii = i + ex[a], jj = j + ey[a];
        if (periodic_x()) ii = (ii + nx_) % nx_;
        if (periodic_y()) jj = (jj + ny_) % ny_;
        if (ii < 0 || ii >= nx_ || jj < 0 || jj >= ny_) continue; // a side boundary's link
        const std::size_t nb = index(ii, jj);
        if (kind_[nb] != wall) continue;
        mask_links_.node.push_back(static_cast<std::int32_t>(node));
        mask_links_.target.push_back(static_cast<std::int32_t>(nb));
        mask_links_.dir.push_back(static_cast<std::uint8_t>(a));
      }
    }
}

template <typename T> void Lattice<T>::rebuild_runs(int j) {
  // The bulk pass goes over whole aligned vectors: a run of fluid is widened to vector bounds over
  // the non-fluid nodes beside it, and runs that then come within four vectors of each other are
  // joined. Vectors cost less than the scalar ends they replace, which dominate the short runs of
  // a packing, and a few vectors over a disc's chord less than a run's start and end (bench
  // moving_discs, one thread, against joining only runs that meet, old and new binaries at once,
  // two pairs each: 59.6 to 63.5 MLUPS; gaps of two or eight vectors 5 and 4 % faster, whole rows
  // 7 %, which would also compute every solid node of a scene with little fluid; borehole_small
  // the same, 7.4 and 7.3 s of LBM compute, 421 broken bonds). A widened node computes
  // nonsense in slots no fluid node reads: in the AA pattern each node has nine slots of its own
  // in a step, and whatever a fluid node pulls from a non-fluid neighbour is written afresh
  // before every pass (links, side boundaries, periodic copies). A closed pore's populations are
  // not kept either: it opens at its own density (open_node).
  constexpr int width = lead_; // one cache line of T, the length of a vector
  constexpr int join = 4 * width;
  std::vector<Run>& runs = runs_[static_cast<std::size_t>(j)];
  runs.clear();
  const std::size_t row = index(0, j);
  const auto first = static_cast<std::int32_t>(row);
  const auto last = static_cast<std::int32_t>(row + stride_ - lead_); // past the row's storage
  std::int32_t count = 0;
  bool widened = false;
  int i = 0;
  while (i < nx_) {
    while (i < nx_ && kind_[row + i] != fluid) ++i;
    const int begin = i;
    while (i < nx_ && kind_[row + i] == fluid) ++i;
    if (i == begin) continue;
    count += i - begin;
    const auto b = static_cast<std::int32_t>(row + begin), e = static_cast<std::int32_t>(row + i);
    const std::int32_t vb = b - (b - first) % width;
    const std::int32_t ve = std::min(last, e + (width - (e - first) % width) % width);
    widened = widened || vb != b || ve != e;
    if (!runs.empty() && runs.back().end + join >= vb) {
      widened = widened || runs.back().end < vb; // the gap's nodes are not fluid either
      runs.back().end = ve;
    } else {
      runs.push_back(Run{vb, ve});
    }
  }
  row_active_[static_cast<std::size_t>(j)] = count;
  row_widened_[static_cast<std::size_t>(j)] = widened;
}

template <typename T> void Lattice<T>::refresh_geometry() {
  if (mask_dirty_) {
    build_mask_links();
    mask_dirty_ = false;
    compact_.valid = false;
  }
  const int nd = disc_count();
  // Most steps of a coupled run change a few discs' links and a few rows, or none: then the loops
  // run on one thread, since waking the other costs more than the work (borehole_small, two
  // threads: this function took 77 us a step against 18 on one, with 5.6 discs and 4 rows changed
  // where any were).
  const auto dirty_discs = std::count(pdirty_.begin(), pdirty_.end(), 1);
  if (dirty_discs > 0) {
    // Compact steps hold the links in their own addresses, the sums of discs at rest by link.
    compact_.valid = false;
    flush_rest_sums();
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads())                             \
    if (dirty_discs >= min_parallel_discs)
    for (int k = 0; k < nd; ++k) {
      if (pdirty_[k]) build_links(k);
      pdirty_[k] = 0;
    }
    index_rest_sums();
  }
  const bool lattice_parallel = std::int64_t(nx_) * ny_ >= min_parallel_nodes;
  const auto dirty_rows = std::count(row_dirty_.begin(), row_dirty_.end(), 1);
#pragma omp parallel for schedule(dynamic, 32)                                                     \
    num_threads(threads()) if (lattice_parallel && dirty_rows >= min_parallel_rows)
  for (int j = 0; j < ny_; ++j)
    if (row_dirty_[static_cast<std::size_t>(j)]) {
      rebuild_runs(j);
      row_dirty_[static_cast<std::size_t>(j)] = 0;
    }
  active_nodes_ = 0;
  for (const std::int32_t count : row_active_) active_nodes_ += count;
}

template void Lattice<float>::move_discs();
template void Lattice<double>::move_discs();
template void Lattice<float>::paint_disc(int, double, bool);
template void Lattice<double>::paint_disc(int, double, bool);
template void Lattice<float>::travel(int, double);
template void Lattice<double>::travel(int, double);
template void Lattice<float>::settle_released(bool);
template void Lattice<double>::settle_released(bool);
template void Lattice<float>::refresh_geometry();
template void Lattice<double>::refresh_geometry();

} // namespace hf::lbm
