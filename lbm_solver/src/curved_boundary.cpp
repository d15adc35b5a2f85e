// Curved particle walls: Yu et al. (2003) interpolated bounce-back on each disc link, written into
// the solid node's slot so the bulk pull finds it, with the momentum exchange of the seed's Eq. 6
// for the force and torque; plain bounce-back on the static solid mask.
#include "hf/lbm/lattice.hpp"
#include "hf/lbm/two_ended_split.hpp"

#include "link_geometry.hpp"
#include "moved_disc_links.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace hf::lbm {

namespace {
constexpr std::size_t prefetch_distance = 8; // links ahead, enough to cover a memory latency

// The populations a link reads and writes: a disc's links touch scattered lines of nine arrays.
template <typename L, typename T> void prefetch_link(const L& link, T* const (&fa)[d2q9::q]) {
  using namespace d2q9;
  const auto x = static_cast<std::size_t>(link.node);
  __builtin_prefetch(fa[link.dir] + x);
  __builtin_prefetch(fa[opposite[link.dir]] + x);
  __builtin_prefetch(fa[link.dir] + static_cast<std::size_t>(link.far));
  __builtin_prefetch(fa[opposite[link.dir]] + static_cast<std::size_t>(link.target), 1);
}
} // namespace

// Splits the discs into `parts` stretches of the lattice with about as much work each
// (link_order_, link_part_): the discs in tiles of 8 rows by 64 columns, row of tiles by row of
// tiles from the bottom, cut where the links so far (and eight for each disc) reach 1/parts of
// them all. Discs side by side read and write the same lines, and handed out in chunks of eight,
// neighbours went to both threads at once, which passed those lines back and forth:
// borehole_small on two threads, three runs each, the link pass took 379-386 us a step so,
// 446-468 with the chunks dealt in turn, 338-357 in two halves of the discs' numbers (which
// follow space in its DEM packing) and 353-360 in bands of rows. Bench moving_discs (discs
// numbered at random), two threads, alternating runs: 181-183 to 186-196 MLUPS.
// Any split gives the same results, so one is kept for 16 passes while the discs and threads stay
// (split every pass, it took 0.6 % of borehole_small's samples).
// `extra`: work the last part does besides its links, in links.
template <typename T> void Lattice<T>::order_link_parts(int parts, std::int64_t extra) {
  const int nd = disc_count();
  const bool same = link_part_.size() == static_cast<std::size_t>(parts) + 1 &&
                    link_order_.size() == static_cast<std::size_t>(nd) &&
                    link_parts_extra_ == extra;
  if (same && (parts == 1 || ++link_parts_age_ < 16)) return;
  link_parts_age_ = 0;
  link_parts_extra_ = extra;
  link_order_.resize(static_cast<std::size_t>(nd));
  if (parts == 1) { // the discs in index order
    link_part_ = {0, nd};
    std::iota(link_order_.begin(), link_order_.end(), 0);
    return;
  }
  constexpr double tile_rows = 8.0, tile_columns = 64.0;
  const int rows = static_cast<int>(ny_ / tile_rows) + 1;
  const int columns = static_cast<int>(nx_ / tile_columns) + 1;
  auto clamped = [](double c, int n) { // any c, NaN too, gives a tile
    return c >= 0.0 ? (c < n ? static_cast<int>(c) : n - 1) : 0;
  };
  auto work = [&](int k) { return 8 + std::int64_t(links_[k].size()); };
  auto tile = [&](int k) {
    return clamped(std::floor(py_[k] / tile_rows), rows) * columns +
           clamped(std::floor(px_[k] / tile_columns), columns);
  };
  // The discs by tile (a counting sort), then the part of each where the work so far crosses
  // the parts' shares, then each part's discs in index order (in the tiles' order
  // borehole_small's LBM compute measured 4.20-4.34 s against 4.07-4.23 s, three runs each on a
  // loaded machine; in index order the link pass took what it did with whole bands a part).
  std::vector<std::int32_t> start(static_cast<std::size_t>(rows) * columns + 1, 0);
  for (int k = 0; k < nd; ++k) ++start[static_cast<std::size_t>(tile(k)) + 1];
  for (std::size_t b = 0; b + 1 < start.size(); ++b) start[b + 1] += start[b];
  std::int64_t total = extra;
  for (int k = 0; k < nd; ++k) {
    link_order_[static_cast<std::size_t>(start[static_cast<std::size_t>(tile(k))]++)] = k;
    total += work(k);
  }
  std::vector<std::int32_t> part(static_cast<std::size_t>(nd));
  link_part_.assign(static_cast<std::size_t>(parts) + 1, 0);
  std::int64_t done = 0;
  for (const std::int32_t k : link_order_) {
    const auto t = static_cast<std::int32_t>(done * parts / total);
    part[static_cast<std::size_t>(k)] = t;
    ++link_part_[static_cast<std::size_t>(t) + 1];
    done += work(k);
  }
  for (int t = 0; t < parts; ++t) link_part_[std::size_t(t) + 1] += link_part_[std::size_t(t)];
  std::vector<std::int32_t> next(link_part_.begin(), link_part_.end() - 1);
  for (int k = 0; k < nd; ++k)
    link_order_[static_cast<std::size_t>(next[static_cast<std::size_t>(part[std::size_t(k)])]++)] =
        k;
}

// With `with_sides`, on more than one thread, the thread that takes the last part also applies the
// sides (and the function says so): no slot a side reads or writes is one a link reads or writes
// (the sides write the ghost ring, the links solid nodes of their discs, and both read fluid
// nodes), so the two may run at once. The caller asks only where no side is periodic: the periodic
// copies must follow the links and precede the sides. A side node costs about 2.5 links
// (borehole_small: its four sides 60-72 us a step, its 44 400 links 350-390 us on two threads). The
// sides' calls of f() find the dense array in sync (the f() calls below, before the region, saw to
// it), so they change nothing the other threads read.
template <typename T> bool Lattice<T>::apply_disc_links(bool with_sides) {
  using namespace d2q9;
  const int nd = disc_count();
  T* fa[q];
  for (int a = 0; a < q; ++a) fa[a] = f(a);
  const int parts = nd >= min_parallel_discs ? threads() : 1;
  const bool sides = with_sides && parts > 1;
  order_link_parts(parts, sides ? 5 * (std::int64_t(nx_) + ny_) : 0);
  // A thread done early takes discs from the end of another's part (two_ended_split.hpp).
  TwoEndedSplit split(link_part_, 4, sides);
#pragma omp parallel num_threads(parts) if (parts > 1)
  split.run(
      [&](std::int32_t p0, std::int32_t p1) {
        for (std::int32_t p = p0; p < p1; ++p)
          disc_links(link_order_[static_cast<std::size_t>(p)],
                     p + 1 < p1 ? link_order_[static_cast<std::size_t>(p) + 1] : -1, fa);
      },
      [&] { apply_sides(); });
  return sides;
}

// Disc k's links; next_disc is the disc the same thread takes after it in its chunk (-1: none),
// whose lines it fetches.
template <typename T> void Lattice<T>::disc_links(int k, int next_disc, T* const (&fa)[d2q9::q]) {
  using namespace d2q9;
  const double rho0 = params_.rho0;
  const T* density = density_.data();
  const std::vector<Link>& links = links_[k];
  if (!links.empty()) pfelt_[k] = 1;
  // The disc's shift since its links were built: the cut points move, the links stay.
  double sx = px_[k] - bx_[k], sy = py_[k] - by_[k];
  if (periodic_x()) sx -= nx_ * std::round(sx / nx_);
  if (periodic_y()) sy -= ny_ * std::round(sy / ny_);
  const double r = pr_[k];
  const bool inverse = pinverse_[k];
  const bool moved = sx != 0.0 || sy != 0.0;
  if (!moved && pvx_[k] == 0.0 && pvy_[k] == 0.0 && pomega_[k] == 0.0) {
    rest_disc_links(k, fa);
    return;
  }
  const T vx = T(pvx_[k]), vy = T(pvy_[k]), om = T(pomega_[k]);
#if defined(__AVX512F__) && defined(__AVX512VL__)
  // A disc in motion: eight links at a time in vector lanes.
  if (density_valid_) {
    const DiscMotion motion{sx, sy, r, pvx_[k], pvy_[k], pomega_[k], inverse, moved};
    // The lines of the disc this thread takes next are fetched at the end of this one.
    const std::vector<Link>& after = links_[next_disc >= 0 ? next_disc : k];
    add_link_sums(k, moved_disc_links(links.data(), links.size(), fa, density, motion, rho0,
                                      after.data(), next_disc >= 0 ? after.size() : 0));
    return;
  }
#else
  (void)next_disc; // only the lanes fetch the next disc's lines
#endif
  double force_x = 0.0, force_y = 0.0, torque = 0.0;
  double dxx = 0.0, dxy = 0.0, dyy = 0.0, dr = 0.0;
  std::int32_t rho_node = -1;
  T rho_w = T(0);
  const std::size_t nl = links.size();
  for (std::size_t l = 0; l < nl; ++l) {
    if (l + prefetch_distance < nl) {
      const Link& next = links[l + prefetch_distance];
      prefetch_link(next, fa);
      __builtin_prefetch(density + static_cast<std::size_t>(next.node));
    }
    const Link& link = links[l];
    const std::size_t xf = static_cast<std::size_t>(link.node);
    const int a = link.dir, b = opposite[a];
    const double fx = link.ox - sx, fy = link.oy - sy;
    const double delta = moved ? wall_fraction(fx, fy, a, r, inverse) : link.delta;
    const LinkWeights<T> lw = link_weights<T>(link.interpolated, delta);
    // The wall point relative to the centre.
    const T rx = T(fx + delta * ex[a]), ry = T(fy + delta * ey[a]);
    // Surface velocity at the cut point, v + omega x (x_w - x_c).
    const T uwx = vx - om * ry, uwy = vy + om * rx;
    const T eu = T(ex[a]) * uwx + T(ey[a]) * uwy;
    T wall_term = T(0);
    if (eu != T(0)) {
      if (density_valid_) {
        rho_w = density[xf];
      } else if (link.node != rho_node) {
        rho_w = T(0);
        for (int c = 0; c < q; ++c) rho_w += fa[c][xf];
        rho_node = link.node;
      }
      wall_term = T(6.0 * w[a]) * rho_w * eu;
    }
    // Yu et al. 2003 (the seed's Eq. 5) with the weights of the link, all values after
    // streaming: f_a(x_b) is what x_f sent towards the wall, f_a(x_f) what arrived from x_ff,
    // f_abar(x_ff) what x_f sent away from the wall. Plain bounce-back where x_ff is not fluid.
    const T f_in = fa[a][xf];
    const T f_arrived = fa[a][static_cast<std::size_t>(link.far)];
    const T f_away = fa[b][xf];
    const T f_out = link_out(lw, f_arrived, f_in, f_away, wall_term);
    fa[b][static_cast<std::size_t>(link.target)] = f_out;
    // The seed's Eq. 6: what the link takes from the fluid, e_a (f_in + f_out), less the
    // reference pressure c_s^2 rho0 (its share on this link, 2 w_a rho0 e_a): a disc feels the
    // gauge pressure, as a rock at rest in fluid at the reference pressure does. Over a wholly
    // wetted disc the share sums to zero, so this only matters where discs touch walls or one
    // another. Not Wen et al.'s 2014 form, (e_a - u_w) f_in - (e_abar - u_w) f_out: with the
    // covered and uncovered nodes' momentum handed over as the lattice sees it (geometry.cpp),
    // its term -u_w (f_in - f_out) counts again the momentum of the mass that crosses the wall,
    // so the disc gains momentum the fluid never lost, and a disc that spins while it moves across
    // the lattice feels a lift that a frame moving with it does not see (moving_disc_test.cpp).
    // With the nodes' momentum taken in the wall's frame instead, Wen's form is as invariant, but
    // a disc that the DEM moves at a window's start covers nodes with no mass through its links,
    // and the fluid's momentum budget missed 11.5 % of the impulse in that test.
    const double gauge = double(f_in) + double(f_out) - 2.0 * w[a] * rho0;
    const double lfx = double(ex[a]) * gauge;
    const double lfy = double(ey[a]) * gauge;
    force_x += lfx;
    force_y += lfy;
    torque += double(rx) * lfy - double(ry) * lfx;
    // The wall term makes the link's force -e_a w_wall 6 w_a rho (e_a . u_w): its derivative in
    // the disc's velocity and angular velocity (u_w = v + omega x r) is the drag of drag().
    const double c = double(lw.wall) * 6.0 * w[a] * rho0;
    const double rxe = double(rx) * ey[a] - double(ry) * ex[a];
    dxx += c * ex[a] * ex[a];
    dxy += c * ex[a] * ey[a];
    dyy += c * ey[a] * ey[a];
    dr += c * rxe * rxe;
  }
  add_link_sums(k, {force_x, force_y, torque, dxx, dxy, dyy, dr});
}

// A disc at rest where its links were built: disc_links with no wall term, the wall point
// and weights those of the build, and f_in + f_out added to the link's sum (RestSums). Compact
// steps do the same, bit for bit.
template <typename T> void Lattice<T>::rest_disc_links(int k, T* const (&fa)[d2q9::q]) {
  using namespace d2q9;
  const std::vector<Link>& links = links_[k];
  double* pair = rest_.pair.data() + rest_.first[static_cast<std::size_t>(k)];
  const std::size_t nl = links.size();
  for (std::size_t l = 0; l < nl; ++l) {
    if (l + prefetch_distance < nl) prefetch_link(links[l + prefetch_distance], fa);
    const Link& link = links[l];
    const auto xf = static_cast<std::size_t>(link.node);
    const int a = link.dir;
    const T f_in = fa[a][xf];
    const T f_out =
        link_out(link_weights<T>(link.interpolated, link.delta),
                 fa[a][static_cast<std::size_t>(link.far)], f_in, fa[opposite[a]][xf], T(0));
    fa[opposite[a]][static_cast<std::size_t>(link.target)] = f_out;
    pair[l] += double(f_in) + double(f_out);
  }
  ++rest_.steps[static_cast<std::size_t>(k)];
}

// The sums of the discs at rest into their force, torque and drag: the momentum exchange of
// disc_links with the wall at rest, e_a (f_in + f_out - 2 w_a rho0) a link and step, and
// its drag terms, the same every step.
template <typename T> void Lattice<T>::flush_rest_sums() {
  using namespace d2q9;
  // Nothing to flush: no parallel region (among moving discs this runs every step).
  if (std::none_of(rest_.steps.begin(), rest_.steps.end(), [](std::int32_t s) { return s > 0; }))
    return;
  const double rho0 = params_.rho0;
  const int nd = static_cast<int>(rest_.steps.size()); // discs added since have no sums yet
#pragma omp parallel for schedule(dynamic, 8) num_threads(threads()) if (nd >= min_parallel_discs)
  for (int k = 0; k < nd; ++k) {
    const auto steps = double(rest_.steps[static_cast<std::size_t>(k)]);
    if (steps == 0.0) continue;
    rest_.steps[static_cast<std::size_t>(k)] = 0;
    double* pair = rest_.pair.data() + rest_.first[static_cast<std::size_t>(k)];
    const std::vector<Link>& links = links_[k];
    if (!links.empty()) pfelt_[k] = 1;
    LinkSums s;
    for (std::size_t l = 0; l < links.size(); ++l) {
      const Link& link = links[l];
      const int a = link.dir;
      const double gauge = pair[l] - steps * 2.0 * w[a] * rho0;
      pair[l] = 0.0;
      const double lfx = double(ex[a]) * gauge, lfy = double(ey[a]) * gauge;
      const double rx = double(T(link.ox + link.delta * ex[a]));
      const double ry = double(T(link.oy + link.delta * ey[a]));
      s.fx += lfx;
      s.fy += lfy;
      s.torque += rx * lfy - ry * lfx;
      const double c =
          double(link_weights<T>(link.interpolated, link.delta).wall) * 6.0 * w[a] * rho0;
      const double rxe = rx * ey[a] - ry * ex[a];
      s.dxx += c * ex[a] * ex[a];
      s.dxy += c * ex[a] * ey[a];
      s.dyy += c * ey[a] * ey[a];
      s.dr += c * rxe * rxe;
    }
    s.dxx *= steps;
    s.dxy *= steps;
    s.dyy *= steps;
    s.dr *= steps;
    add_link_sums(k, s);
  }
}

// RestSums' place of every disc's links, after links were built. The sums were flushed before,
// which left every one of them zero: the arrays only grow (a full refill every time links change
// would clear a megabyte a step among 3000 moving discs).
template <typename T> void Lattice<T>::index_rest_sums() {
  const int nd = disc_count();
  rest_.first.assign(static_cast<std::size_t>(nd) + 1, 0);
  for (int k = 0; k < nd; ++k)
    rest_.first[static_cast<std::size_t>(k) + 1] =
        rest_.first[static_cast<std::size_t>(k)] + static_cast<std::int32_t>(links_[k].size());
  rest_.steps.resize(static_cast<std::size_t>(nd), 0);
  rest_.pair.resize(static_cast<std::size_t>(rest_.first.back()), 0.0);
}

template <typename T> void Lattice<T>::apply_mask_links() {
  using namespace d2q9;
  const std::size_t nl = mask_links_.node.size();
  T* fa[q];
  for (int a = 0; a < q; ++a) fa[a] = f(a);
  const std::uint8_t* kind = kind_.data();
#pragma omp parallel for schedule(static) num_threads(threads()) if (nl >= min_parallel_links)
  for (std::size_t l = 0; l < nl; ++l) {
    const std::size_t xf = static_cast<std::size_t>(mask_links_.node[l]);
    if (kind[xf] != static_cast<std::uint8_t>(NodeKind::Fluid)) continue; // covered by a disc
    const int a = mask_links_.dir[l];
    fa[opposite[a]][static_cast<std::size_t>(mask_links_.target[l])] = fa[a][xf];
  }
}

template bool Lattice<float>::apply_disc_links(bool);
template bool Lattice<double>::apply_disc_links(bool);
template void Lattice<float>::disc_links(int, int, float* const (&)[d2q9::q]);
template void Lattice<double>::disc_links(int, int, double* const (&)[d2q9::q]);
template void Lattice<float>::rest_disc_links(int, float* const (&)[d2q9::q]);
template void Lattice<double>::rest_disc_links(int, double* const (&)[d2q9::q]);
template void Lattice<float>::flush_rest_sums();
template void Lattice<double>::flush_rest_sums();
template void Lattice<float>::index_rest_sums();
template void Lattice<double>::index_rest_sums();
template void Lattice<float>::apply_mask_links();
template void Lattice<double>::apply_mask_links();

} // namespace hf::lbm
