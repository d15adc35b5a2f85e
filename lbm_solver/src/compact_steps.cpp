// Steps over the fluid nodes alone, for a scene whose geometry cannot change within the call:
// discs at rest, no injection, sides periodic or walls at rest, and few fluid nodes (a porous
// medium from a solid mask or a packing of fixed discs). The dense rows pay for every short run
// of fluid; here the fluid nodes are one list, updated in place in the AA pattern (Bailey et al.
// 2009) like the dense lattice: even steps read and write a node's own nine slots, contiguous;
// odd steps go through one table of the eight slots each node reads (and writes back), with plain
// bounce-back and the periodic wrap folded in. The nodes go in blocks, and right after a block
// the disc links whose later node is in it overwrite the bounced-back value with Yu et al.'s for
// the next step, while the slots their nodes have just written are in the cache (as a pass of its
// own before the step, disc by disc, the links cost about twice the step itself). The arithmetic
// is the dense passes', so the populations and forces come out bit for bit the same; the dense
// array is the state between calls, as the dense step leaves it: before the links.
#include "hf/lbm/lattice.hpp"

#include "collision.hpp"
#include "hf/lbm/two_ended_split.hpp"
#include "vec512.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>

namespace hf::lbm {

namespace {
constexpr std::size_t compact_block = 64; // nodes a compact step takes at a time
template <typename T> constexpr std::size_t slots_per_line = 64 / sizeof(T);
// The sweep's parts per thread on more than one. A thread done early takes parts from the top of
// another's share (two_ended_split.hpp), since the cores of this shared machine do not run alike:
// in bench porous on two threads one core's share took 12 to 40 % longer than the other's, the
// same either way round. Each cut between parts makes some 260 links early. Eight a thread: the
// packing's cost 2.10 to 2.21 f against 2.27 to 2.45 with one, the mask's 1.61 to 1.64 against
// 1.65 to 1.71 (bench porous and porous_mask, two threads, old and new binaries alternating,
// seven and three pairs).
constexpr int parts_per_thread = 8;
// Whether the compact steps and copies over nf fluid nodes go on threads.
inline bool threaded(std::size_t nf) {
  return std::int64_t(nf) >= Lattice<double>::min_parallel_nodes;
}
// The first block of part i of a sweep of `blocks` in `parts`.
inline std::size_t part_first_block(std::size_t blocks, std::size_t i, int parts) {
  return blocks * i / static_cast<std::size_t>(parts);
}
} // namespace

// On the Intel Xeon the gathers and scatters were the faster (see odd_block); on the AMD EPYC
// (Zen 5) scalar access was, the ways in turn (bench, one thread, two rounds): porous_mask 2.21
// and 2.04 f against 3.06 and 3.94 with gathers and scatters for the odd steps (gathers with
// scalar stores 3.77 and 2.92, scalar loads with scatters 2.99 and 2.20), and with the links
// scalar too the packing 3.27 to 3.99 f against 3.70 to 5.01 (four pairs, pinned to one core).
// The moving discs' link pass (moved_disc_links.hpp) keeps its lanes there: 0.25 to 0.26 of the
// bulk rate against 0.11 to 0.14 scalar.
bool uses_gathers(IndexedAccess access) {
#if defined(__AVX512F__)
  return access == IndexedAccess::Gathers ||
         (access == IndexedAccess::Auto && __builtin_cpu_is("intel"));
#else
  (void)access;
  return false;
#endif
}

template <typename T> bool Lattice<T>::compact_eligible() const {
  // Closed pores change which nodes are fluid as they open.
  if (!params_.compact_steps || params_.skip_closed || injection_.mode != InjectionMode::None)
    return false;
  // Nodes a disc covered or released, not yet settled (a disc moved and back between calls): the
  // dense step settles them.
  if (!released_.empty() || !changed_.empty()) return false;
  // A disc at rest where its links were built: no wall term, no node changes side.
  for (int k = 0; k < disc_count(); ++k)
    if (pvx_[k] != 0.0 || pvy_[k] != 0.0 || pomega_[k] != 0.0 || px_[k] != bx_[k] ||
        py_[k] != by_[k])
      return false;
  for (const SideBoundary& b : sides_)
    if (b.kind != BoundaryKind::Periodic &&
        !(b.kind == BoundaryKind::Wall && b.velocity[0] == 0.0 && b.velocity[1] == 0.0))
      return false;
  // The slots are 32-bit indices (as the gathers take them), each direction's rounded up to
  // whole lines (build_compact).
  if (double(d2q9::q) * double(active_nodes_ + slots_per_line<T>) >=
      double(std::numeric_limits<std::int32_t>::max()))
    return false;
  // Odd steps go through a table: above about half fluid the dense rows cost less (measured on
  // the Intel Xeon, with gathers and scatters).
  return double(active_nodes_) <= max_compact_fraction * double(nx_) * double(ny_);
}

template <typename T> void Lattice<T>::build_compact() {
  using namespace d2q9;
  Compact& c = compact_;
  c.node.clear();
  std::vector<std::int32_t> id(n_, -1);
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const std::size_t x = index(i, j);
      if (kind_[x] != static_cast<std::uint8_t>(NodeKind::Fluid)) continue;
      id[x] = static_cast<std::int32_t>(c.node.size());
      c.node.push_back(static_cast<std::int32_t>(x));
    }
  const std::size_t nf = c.node.size();
  // Each direction's slots start on a cache line, so that the even steps' vectors are aligned:
  // bench porous_mask, one thread, runs in turn on one core, three pairs: 100.3, 100.5, 101.2
  // against 107.7, 114.5, 103.1 MLUPS (with the odd steps of register_block, and the slots
  // rounded up to two lines then, which aligns them alike).
  const std::size_t ns = (nf + slots_per_line<T> - 1) / slots_per_line<T> * slots_per_line<T>;
  c.stride = ns;
  // Odd steps: direction a arrives at k from k - e_a, whose post-collision value of a sits in its
  // own slot opp(a); where k - e_a is not fluid, the value bounces back from k's own slot a.
  // Between an odd and an even step the dense array keeps that value where the dense odd step
  // left it, before its boundary passes move it: post-collision (a, y) at y + e_a in slot a
  // (beyond a periodic side, in the ghost beside y), or, bounced back, post-collision (opp(a), k)
  // in the slot opp(a) of the solid node k - e_a. `even` is that dense address.
  const auto stride = static_cast<std::ptrdiff_t>(stride_);
  c.odd.assign((q - 1) * nf, 0);
  c.even.assign(q * nf, 0);
  for (std::size_t k = 0; k < nf; ++k) {
    const auto x = static_cast<std::size_t>(c.node[k]);
    const int i = column(x), j = row(x);
    c.even[k] = static_cast<std::ptrdiff_t>(x);
    for (int a = 1; a < q; ++a) {
      const std::size_t y = wrapped(i - ex[a], j - ey[a]);
      const std::int32_t up = id[y];
      const std::ptrdiff_t shift = ex[a] + ey[a] * stride;
      c.odd[(a - 1) * nf + k] = static_cast<std::int32_t>(
          up >= 0 ? opposite[a] * ns + static_cast<std::size_t>(up) : a * ns + k);
      c.even[a * nf + k] =
          up >= 0 ? a * static_cast<std::ptrdiff_t>(n_) + static_cast<std::ptrdiff_t>(y) + shift
                  : opposite[a] * static_cast<std::ptrdiff_t>(n_) + static_cast<std::ptrdiff_t>(x) -
                        shift;
    }
  }
  // Disc links. The slot of (a, y) before an odd step is opp(a) at y; before an even step the
  // value arriving at y in direction a is in slot a at y. So f_in (towards the wall, bounced back)
  // is slot opp(a) at x_f in both phases; x_f's value away from the wall and x_ff's towards it are
  // slot a at x_f and slot opp(a) at x_ff, one way round before odd steps and the other before
  // even ones. In both phases the slots a link reads and writes are those x_f and x_ff update, and
  // no other node's, so the link can run any time between the step of the later of the two (its
  // key) and the next step of the earlier.
  CompactLinks& cl = c.links;
  cl = CompactLinks{};
  const int nd = disc_count();
  struct Update {
    std::int32_t key, last, in, own, far, link;
    T arrived, near;
    bool early = false;
  };
  std::vector<Update> updates;
  for (int k = 0; k < nd; ++k)
    for (std::size_t l = 0; l < links_[k].size(); ++l) {
      const Link& link = links_[k][l];
      const int a = link.dir, b = opposite[a];
      const auto xf = id[static_cast<std::size_t>(link.node)];
      const auto xff = link.interpolated ? id[static_cast<std::size_t>(link.far)] : xf;
      const LinkWeights<T> lw = link_weights<T>(link.interpolated, link.delta);
      const auto in = static_cast<std::int32_t>(b * ns + std::size_t(xf));
      // Yu et al.'s weights of f_in and f_away are the same. Plain bounce-back reads f_in alone:
      // its three slots are f_in's, weighted 1, 0, 0 (exactly f_in).
      const bool yu = link.interpolated;
      const auto own = yu ? static_cast<std::int32_t>(a * ns + std::size_t(xf)) : in;
      const auto far = yu ? static_cast<std::int32_t>(b * ns + std::size_t(xff)) : in;
      updates.push_back({std::min(xf, xff), std::max(xf, xff), in, own, far,
                         rest_.first[static_cast<std::size_t>(k)] + static_cast<std::int32_t>(l),
                         yu ? lw.arrived : T(1), yu ? lw.in : T(0)});
    }
  cl.pair.assign(updates.size(), 0.0);
  // The sweep goes in parts. A link whose second node lies in a later part than its first runs
  // before the sweep (early); the others in the order of their later node.
  const std::size_t blocks = (nf + compact_block - 1) / compact_block;
  cl.parts = threaded(nf) && threads() > 1 ? threads() * parts_per_thread : 1;
  auto end_of_part = [&](std::size_t key) {
    std::size_t part = 0;
    while (part_first_block(blocks, part + 1, cl.parts) * compact_block <= key) ++part;
    return part_first_block(blocks, part + 1, cl.parts) * compact_block;
  };
  for (Update& u : updates) {
    u.early = std::size_t(u.last) >= end_of_part(std::size_t(u.key));
    u.key = u.last;
  }
  std::stable_sort(updates.begin(), updates.end(), [](const Update& u, const Update& v) {
    return u.early != v.early ? u.early : u.key < v.key;
  });
  cl.block_first.assign(blocks + 1, 0);
  for (const Update& u : updates) {
    if (u.early)
      ++cl.early;
    else
      ++cl.block_first[static_cast<std::size_t>(u.key) / compact_block + 1];
    cl.in.push_back(u.in);
    cl.own.push_back(u.own);
    cl.far.push_back(u.far);
    cl.link.push_back(u.link);
    cl.arrived.push_back(u.arrived);
    cl.near.push_back(u.near);
  }
  cl.saved.assign(updates.size(), T(0));
  cl.block_first[0] = cl.early;
  for (std::size_t b = 0; b < blocks; ++b) cl.block_first[b + 1] += cl.block_first[b];
  c.f = AlignedBuffer<T>(q * ns);
  c.valid = true;
  c.current = false;
}

namespace {

#if defined(__AVX512F__)
// GCC 12's AVX-512 intrinsics start from _mm512_undefined_*(), which -Wmaybe-uninitialized takes
// for an uninitialized read (GCC bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// pair[l] += double(f_in[l]) + double(f_out[l]) for each lane l, as the scalar loop adds them
// (with `finite_only`, only where that is finite).
template <typename T>
void add_pair_sums(double* pair, Vec512<T> f_in, Vec512<T> f_out, bool finite_only) {
  auto add = [finite_only](double* at, __m512d sum) {
    const __mmask8 use =
        finite_only ? _mm512_cmp_pd_mask(_mm512_sub_pd(sum, sum), _mm512_setzero_pd(), _CMP_EQ_OQ)
                    : __mmask8(0xff);
    const __m512d before = _mm512_loadu_pd(at);
    _mm512_storeu_pd(at, _mm512_mask_add_pd(before, use, before, sum));
  };
  if constexpr (sizeof(T) == 8) {
    add(pair, __m512d((f_in + f_out).v));
  } else {
    const __m512 in = f_in.v, out = f_out.v;
    const __m256 halves[2][2] = {{_mm512_castps512_ps256(in), _mm512_castps512_ps256(out)},
                                 {_mm512_castps512_ps256(_mm512_shuffle_f32x4(in, in, 0xee)),
                                  _mm512_castps512_ps256(_mm512_shuffle_f32x4(out, out, 0xee))}};
    for (int h = 0; h < 2; ++h)
      add(pair + 8 * h,
          _mm512_add_pd(_mm512_cvtps_pd(halves[h][0]), _mm512_cvtps_pd(halves[h][1])));
  }
}
#pragma GCC diagnostic pop
#endif

// Disc link updates [u0, u1) of CompactLinks `cl` before an odd step (Odd) or an even one: Yu et
// al.'s value written over the bounced-back one, and f_in + f_out added to the update's sum. Links
// run for the next step keep f_in in `saved`, for undo_links, and add their sum only where it is
// finite: after a step that passes the health check it always is, so only the step that stops
// the call can give another, a NaN that the dense step, which never runs those links, would not
// have in its forces (the check costs nothing measurable: 135.6 against 135.4 MLUPS). With
// AVX-512 a vector of links at a time, the slots gathered and f_out scattered: a link writes only
// its f_in slot, which no other link reads or writes (two links may read the same slot), so the
// order does not matter. Bench porous, one thread, old and new binaries at once, one per core, six
// pairs: 124.6 to 129.3 MLUPS, medians (as a pass before the step's blocks, whose slots were not
// yet in the cache, the lanes had been no faster). Scalar where `gathers` is false.
template <bool Odd, typename Links, typename T>
void run_links(const Links& cl, T* g, double* pair, T* saved, std::int32_t u0, std::int32_t u1,
               bool gathers) {
#if defined(__AVX512F__)
  using V = Vec512<T>;
  const auto all = typename V::Mask(~typename V::Mask(0));
  for (; gathers && u1 - u0 >= V::lanes; u0 += V::lanes) {
    const auto at = static_cast<std::size_t>(u0);
    const V f_in = gather_lanes(V(T(0)), all, cl.in.data() + at, g);
    const V f_own = gather_lanes(V(T(0)), all, cl.own.data() + at, g);
    const V f_far = gather_lanes(V(T(0)), all, cl.far.data() + at, g);
    const V f_away = Odd ? f_own : f_far, f_arrived = Odd ? f_far : f_own;
    const V arrived = V::loadu(cl.arrived.data() + at), near = V::loadu(cl.near.data() + at);
    // link_out's rounding as the compiler contracts it in the scalar loop.
    const V f_out = fma(near, f_away, fma(arrived, f_arrived, near * f_in));
    scatter_lanes(f_out, all, cl.in.data() + at, g);
    add_pair_sums(pair + at, f_in, f_out, saved != nullptr);
    if (saved) f_in.storeu(saved + at);
  }
#else
  (void)gathers;
#endif
  for (std::int32_t u = u0; u < u1; ++u) {
    const auto at = static_cast<std::size_t>(u);
    const auto in = static_cast<std::size_t>(cl.in[at]);
    const auto own = static_cast<std::size_t>(cl.own[at]);
    const auto far = static_cast<std::size_t>(cl.far[at]);
    const T f_in = g[in];
    const T f_away = g[Odd ? own : far], f_arrived = g[Odd ? far : own];
    const LinkWeights<T> lw{cl.arrived[at], cl.near[at], cl.near[at], T(0)};
    const T f_out = link_out(lw, f_arrived, f_in, f_away, T(0));
    g[in] = f_out;
    const double sum = double(f_in) + double(f_out);
    if (!saved || std::isfinite(sum)) pair[at] += sum;
    if (saved) saved[at] = f_in;
  }
}

// Takes back the links [u0, u1) that run_links ran for the next step: f_in back in its slot, and
// the finite sums back out (to round-off).
template <typename Links, typename T>
void undo_links(const Links& cl, T* g, double* pair, const T* saved, std::int32_t u0,
                std::int32_t u1) {
  for (std::int32_t u = u0; u < u1; ++u) {
    const auto at = static_cast<std::size_t>(u);
    const auto in = static_cast<std::size_t>(cl.in[at]);
    const double sum = double(saved[at]) + double(g[in]);
    if (std::isfinite(sum)) pair[at] -= sum;
    g[in] = saved[at];
  }
}

template <typename M, bool Odd, typename T> struct CompactKernel {
  T* f;
  const std::int32_t* odd;
  std::size_t nf;     // nodes, and the odd table's entries a direction
  std::size_t stride; // slots a direction in f
  CollisionCoefficients<T> c;
  bool gathers; // uses_gathers
  static constexpr auto block = static_cast<std::ptrdiff_t>(compact_block);

  // One step over every fluid node, block by block; returns the max |u|^2 and the count of bad
  // nodes, as the dense bulk pass does. The links that cross from one part to another run before
  // the sweep, shared among the threads (no two write one slot); the others, in the first step of a
  // call, before their part, and for each later step right after the block of their later node in
  // the step before, while the slots they read are in the cache. The last step runs none for the
  // next: between calls the state is before the links, as the dense step expects it. Links run for
  // the next step keep their f_in in `saved`, so that a step that stops the call can take them
  // back. Bench porous, one thread, old and new binaries at once, one per core, six pairs: 117.4 to
  // 126.0 MLUPS, medians, against the links just before the block of their earlier node, which
  // waited on their slots with 32 links ahead fetched (in the new order 112.1 with them fetched
  // against 121.4 without; without the store to `saved`, 129.6 against 126.2; with the sums before
  // kept as well, for an exact undo, 128.4 against 136.2).
  template <typename Links>
  void operator()(const Links& cl, double* pair, T* saved, int threads, bool parallel, bool first,
                  bool last, T& max_u2, std::int64_t& bad) const {
    T mu2 = T(0);
    std::int64_t nbad = 0;
    const auto n = static_cast<std::ptrdiff_t>(nf);
    const std::ptrdiff_t blocks = (n + block - 1) / block;
    TwoEndedSplit split(even_segments(cl.parts, parallel ? threads : 1), 1);
#pragma omp parallel num_threads(threads) if (parallel) reduction(max : mu2) reduction(+ : nbad)
    {
      const std::int64_t nt = omp_get_num_threads(), t = omp_get_thread_num();
      run_links<Odd>(cl, f, pair, static_cast<T*>(nullptr),
                     static_cast<std::int32_t>(cl.early * t / nt),
                     static_cast<std::int32_t>(cl.early * (t + 1) / nt), gathers);
#pragma omp barrier
      split.run([&](std::int64_t p0, std::int64_t p1) {
        for (auto part = p0; part < p1; ++part)
          run_part(cl, pair, saved, blocks, static_cast<int>(part), first, last, mu2, nbad);
      });
    }
    max_u2 = mu2;
    bad = nbad;
  }

  // Part `part` of the sweep, block by block, with its links (see operator()).
  template <typename Links>
  void run_part(const Links& cl, double* pair, T* saved, std::ptrdiff_t blocks, int part,
                bool first, bool last, T& mu2, std::int64_t& nbad) const {
    const auto n = static_cast<std::ptrdiff_t>(nf);
    const auto b0 = static_cast<std::ptrdiff_t>(
        part_first_block(std::size_t(blocks), std::size_t(part), cl.parts));
    const auto b1 = static_cast<std::ptrdiff_t>(
        part_first_block(std::size_t(blocks), std::size_t(part) + 1, cl.parts));
    if (first)
      run_links<Odd>(cl, f, pair, static_cast<T*>(nullptr), cl.block_first[std::size_t(b0)],
                     cl.block_first[std::size_t(b1)], gathers);
    for (auto b = b0; b < b1; ++b) {
      const std::ptrdiff_t k0 = b * block, k1 = std::min(n, k0 + block);
      if constexpr (Odd)
        odd_block(k0, k1, mu2, nbad);
      else
        even_block(k0, k1, mu2, nbad);
      if (!last)
        run_links<!Odd>(cl, f, pair, saved, cl.block_first[std::size_t(b)],
                        cl.block_first[std::size_t(b) + 1], gathers);
    }
  }

  // Even steps, nodes [k0, k1): the node's own slots, contiguous over k.
  void even_block(std::ptrdiff_t k0, std::ptrdiff_t k1, T& max_u2, std::int64_t& bad) const {
    T* const g = f;
    const auto n = static_cast<std::ptrdiff_t>(stride);
    const CollisionCoefficients<T> cc = c; // else reloaded every iteration, past the stores
    T mu2 = max_u2;
    std::int64_t nbad = 0;
#pragma omp simd reduction(max : mu2) reduction(+ : nbad)
    for (std::ptrdiff_t k = k0; k < k1; ++k) {
      T fx[d2q9::q];
#pragma GCC unroll 9
      for (int a = 0; a < d2q9::q; ++a) fx[a] = g[a * n + k];
      T rho, u2;
      collide<M>(fx, cc, rho, u2);
      // Each value leaves through the slot its opposite came in by (in place, AA pattern).
#pragma GCC unroll 9
      for (int a = 0; a < d2q9::q; ++a) g[d2q9::opposite[a] * n + k] = fx[a];
      mu2 = std::max(mu2, u2);
      nbad += bad_node(rho);
    }
    max_u2 = mu2;
    bad += nbad;
  }

  // Odd steps by scalar access: the slots of nodes [k0, k0 + m) from the table into a buffer in
  // L1, by scalar loads, kept scalar and out of line (the compiler would turn this loop into
  // gathers, which cost more on the AMD EPYC: 1.88 ms an odd step against 1.69, bench
  // porous_mask, one thread, alternating runs, in a build without AVX-512).
  __attribute__((optimize("no-tree-vectorize"), noinline)) static void
  load_slots(const T* g, const std::int32_t* table, std::ptrdiff_t n, std::ptrdiff_t k0,
             std::ptrdiff_t m, T (&buf)[d2q9::q][block]) {
    for (std::ptrdiff_t l = 0; l < m; ++l) {
      buf[0][l] = g[k0 + l];
#pragma GCC unroll 8
      for (int a = 1; a < d2q9::q; ++a) buf[a][l] = g[table[(a - 1) * n + k0 + l]];
    }
  }
  // Odd steps by scalar access: each value of nodes [k0, k0 + m) but the rest leaves through the
  // slot its opposite came in by (in place, AA pattern), by scalar stores.
  __attribute__((optimize("no-tree-vectorize"), noinline)) static void
  store_slots(T* g, const std::int32_t* table, std::ptrdiff_t n, std::ptrdiff_t k0,
              std::ptrdiff_t m, const T (&buf)[d2q9::q][block]) {
    for (std::ptrdiff_t l = 0; l < m; ++l) {
#pragma GCC unroll 8
      for (int a = 1; a < d2q9::q; ++a) g[table[(d2q9::opposite[a] - 1) * n + k0 + l]] = buf[a][l];
    }
  }
  // Odd steps, nodes [k0, k1): each node's slots through the table (direction by direction, so
  // that one vector of indices serves one lane per node), the collision in whole vectors as the
  // dense odd pass does it (so that both round alike), the values back through the same table.
  // With AVX-512 the loads are gathers, which on the Intel Xeon beat scalar loads (bench
  // porous_mask, one thread, old and new binaries at once, one per core, four pairs: 142 against
  // 118 MLUPS, medians, with scatters for the stores), and so are the stores: scalar stores from
  // a buffer in L1 beat scatters (150 against 142 MLUPS, eight pairs) until the next vector's
  // gathers went before this vector's collision (below), then scatters beat them (187.9 against
  // 181.2 MLUPS, six pairs). Where gathers are not the faster (uses_gathers), scalar loads and
  // stores (register_block with AVX-512), the collision still in whole vectors. Both collision
  // loops are flattened: left to itself the compiler calls the forced collision once per vector
  // (121 against 110 MLUPS, the same way).
  void odd_block(std::ptrdiff_t k0, std::ptrdiff_t k1, T& max_u2, std::int64_t& bad) const {
    std::ptrdiff_t done = 0;
#if defined(__AVX512F__)
    if (gathers) {
      gathered_block(k0, k1, max_u2, bad);
      return;
    }
    done = register_block(k0, k1, max_u2, bad);
#endif
    buffered_block(k0 + done, k1, max_u2, bad);
  }

  // Odd steps of nodes [k0, k1) through a buffer in L1.
  void buffered_block(std::ptrdiff_t k0, std::ptrdiff_t k1, T& max_u2, std::int64_t& bad) const {
    if (k0 == k1) return;
    alignas(64) T buf[d2q9::q][block];
    const std::ptrdiff_t m = k1 - k0;
    const auto n = static_cast<std::ptrdiff_t>(nf);
    load_slots(f, odd, n, k0, m, buf);
    collide_buffer(buf, m, max_u2, bad);
    for (std::ptrdiff_t l = 0; l < m; ++l) f[k0 + l] = buf[0][l];
    store_slots(f, odd, n, k0, m, buf);
  }

  // The collision of the m nodes whose slots are in buf, in place: with AVX-512 in whole vectors
  // as the dense odd pass does it (so that both round alike), else the compiler's loop.
  [[gnu::flatten]] void collide_buffer(T (&buf)[d2q9::q][block], std::ptrdiff_t m, T& max_u2,
                                       std::int64_t& bad) const {
    using namespace d2q9;
#if defined(__AVX512F__)
    using V = Vec512<T>;
    using Mask = typename V::Mask;
    constexpr std::ptrdiff_t width = V::lanes;
    const CollisionCoefficients<V> cv = broadcast(c);
    V mu2v(max_u2);
    std::int64_t nbad = 0;
    for (std::ptrdiff_t l = 0; l < m; l += width) {
      const Mask live = first_lanes<T>(m - l);
      V fx[q];
      // A fluid at rest in the lanes past the last node.
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a) fx[a] = V::load(&buf[a][l], live, V(w[a]));
      collide_lanes<M>(fx, cv, live, mu2v, nbad);
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a) fx[a].store(&buf[a][l]);
    }
    const T mu2 = max_lane(mu2v);
#else
    T mu2 = max_u2;
    std::int64_t nbad = 0;
#pragma omp simd reduction(max : mu2) reduction(+ : nbad)
    for (std::ptrdiff_t l = 0; l < m; ++l) {
      T fx[q];
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a) fx[a] = buf[a][l];
      T rho, u2;
      collide<M>(fx, c, rho, u2);
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a) buf[a][l] = fx[a];
      mu2 = std::max(mu2, u2);
      nbad += bad_node(rho);
    }
#endif
    max_u2 = mu2;
    bad += nbad;
  }

#if defined(__AVX512F__)
  // Odd steps by scalar access, the whole vectors of nodes [k0, k1) (returns how many nodes that
  // is; the rest go through the buffer): each vector of slots put together from scalar loads in
  // registers, and taken apart into scalar stores, with no buffer between (assemble_lanes). On the
  // AMD EPYC, bench porous_mask, one thread, against the buffer for every node, runs in turn on
  // one core, three pairs: 80.4, 88.1, 95.3 against 127.8, 132.8, 135.5 MLUPS (2.74 to 2.80 f
  // against 1.66 to 1.87 f; with the slots aligned, above). Loading the next vector's slots before
  // this one's collision, as gathered_block does, gained nothing here.
  [[gnu::flatten]] std::ptrdiff_t register_block(std::ptrdiff_t k0, std::ptrdiff_t k1, T& max_u2,
                                                 std::int64_t& bad) const {
    using namespace d2q9;
    using V = Vec512<T>;
    constexpr std::ptrdiff_t width = V::lanes;
    T* const g = f;
    const std::int32_t* const table = odd;
    const auto n = static_cast<std::ptrdiff_t>(nf);
    const CollisionCoefficients<V> cv = broadcast(c);
    V mu2v(max_u2);
    std::int64_t nbad = 0;
    std::ptrdiff_t k = k0;
    for (; k + width <= k1; k += width) {
      V fx[q];
      fx[0] = V::loadu(g + k);
#pragma GCC unroll 8
      for (int a = 1; a < q; ++a) fx[a] = assemble_lanes(table + (a - 1) * n + k, g);
      collide_lanes<M>(fx, cv, typename V::Mask(~typename V::Mask(0)), mu2v, nbad);
      fx[0].storeu(g + k);
#pragma GCC unroll 8
      for (int a = 1; a < q; ++a) disperse_lanes(fx[a], table + (opposite[a] - 1) * n + k, g);
    }
    max_u2 = max_lane(mu2v);
    bad += nbad;
    return k - k0;
  }

  // Odd steps by gathers and scatters, the slots of the next vector gathered before this vector's
  // collision, so that their waits on the cache overlap its arithmetic: in a profile of
  // porous_mask the samples sat on the instructions after the gathers and after the division that
  // waits for them. No slot the next vector reads is one this vector writes (each slot has one
  // node that reads and writes it in a step), so the values are the same. Bench porous_mask, one
  // thread, old and new binaries at once, one per core, eight pairs: 169.8 to 178.0 MLUPS, medians
  // (two vectors ahead: no better; half the directions ahead: slower).
  [[gnu::flatten]] void gathered_block(std::ptrdiff_t k0, std::ptrdiff_t k1, T& max_u2,
                                       std::int64_t& bad) const {
    using namespace d2q9;
    using V = Vec512<T>;
    using Mask = typename V::Mask;
    constexpr std::ptrdiff_t width = V::lanes;
    T* const g = f;
    const std::int32_t* const table = odd;
    const std::ptrdiff_t m = k1 - k0;
    const auto n = static_cast<std::ptrdiff_t>(nf);
    const CollisionCoefficients<V> cv = broadcast(c);
    V mu2v(max_u2);
    std::int64_t nbad = 0;
    V ahead[q];
    auto fetch = [&](std::ptrdiff_t l) {
      const std::ptrdiff_t k = k0 + l;
      const Mask live = first_lanes<T>(m - l);
      // A fluid at rest in the lanes past the last node.
      ahead[0] = V::load(g + k, live, V(w[0]));
#pragma GCC unroll 8
      for (int a = 1; a < q; ++a)
        ahead[a] = gather_lanes(V(w[a]), live, table + (a - 1) * n + k, g);
    };
    fetch(0);
    for (std::ptrdiff_t l = 0; l < m; l += width) {
      const std::ptrdiff_t k = k0 + l;
      const Mask live = first_lanes<T>(m - l);
      V fx[q];
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a) fx[a] = ahead[a];
      if (l + width < m) fetch(l + width);
      collide_lanes<M>(fx, cv, live, mu2v, nbad);
      fx[0].store(g + k, live);
#pragma GCC unroll 8
      for (int a = 1; a < q; ++a) scatter_lanes(fx[a], live, table + (opposite[a] - 1) * n + k, g);
    }
    max_u2 = max_lane(mu2v);
    bad += nbad;
  }
#endif
};

} // namespace

// Before an odd step the compact slot a of node k is the dense raw slot a of k (each node's own
// slots after an even step); before an even step it is where build_compact says. Every compact
// slot has a dense address of its own, so the copy goes node by node, for dense addresses that go
// up, and in parallel, since the other thread would otherwise wait: a profile of bench
// porous_mask on two threads had 2.2 % of its samples in the copy and 5 % in the runtime's waits,
// against 17 % in the compact steps; in parallel 212 to 245 MLUPS (old and new binaries
// alternating, medians of four runs each).
template <typename T> void Lattice<T>::copy_compact(bool in) const {
  using namespace d2q9;
  const Compact& c = compact_;
  const std::size_t nf = c.node.size();
  const bool parallel = threaded(nf);
  T* dense = pop_.data();
  T* packed = compact_.f.data();
#pragma omp parallel for schedule(static) num_threads(threads()) if (parallel)
  for (std::size_t k = 0; k < nf; ++k)
    for (int a = 0; a < q; ++a) {
      const std::size_t slot = a * c.stride + k;
      const std::ptrdiff_t at =
          swapped_ ? a * static_cast<std::ptrdiff_t>(n_) + c.node[k] : c.even[a * nf + k];
      if (in)
        packed[slot] = dense[at];
      else
        dense[at] = packed[slot];
    }
}

// The sum total_mass() takes over the dense array, in its order (node by node along the rows,
// direction by direction), of the same values: bit for bit the same. f(a) at node k is slot
// opp(a) of k before an odd step; before an even step it has streamed on to where the odd table
// of direction opp(a) reads, which is slot a of the next node along e_a, or slot opp(a) of k
// where that node is not fluid.
template <typename T> double Lattice<T>::compact_mass() const {
  using namespace d2q9;
  const Compact& c = compact_;
  const std::size_t nf = c.node.size();
  const T* g = c.f.data();
  double mass = 0.0;
  for (std::size_t k = 0; k < nf; ++k) {
    double rho = g[k];
    for (int a = 1; a < q; ++a) {
      const std::size_t b = static_cast<std::size_t>(opposite[a]);
      rho += g[swapped_ ? b * c.stride + k : static_cast<std::size_t>(c.odd[(b - 1) * nf + k])];
    }
    mass += rho;
  }
  return mass;
}

template <typename T> void Lattice<T>::compact_step(int n) {
  using namespace d2q9;
  if (!compact_.valid) build_compact();
  Compact& c = compact_;
  const std::size_t nf = c.node.size();
  const bool parallel = threaded(nf);
  if (!c.current) copy_compact(true);
  c.current = true;
  std::fill(c.links.pair.begin(), c.links.pair.end(), 0.0);
  const bool forced = params_.body_force[0] != 0.0 || params_.body_force[1] != 0.0;
  const CollisionCoefficients<T> coefficients = make_coefficients<T>(params_);
  // The sums by link of the steps done, for the forces as the dense passes give them; also when
  // a step stops the call.
  int done = 0;
  auto settle = [&] {
    const CompactLinks& cl = c.links;
    for (std::size_t u = 0; u < cl.pair.size(); ++u)
      rest_.pair[static_cast<std::size_t>(cl.link[u])] += cl.pair[u];
    for (int k = 0; k < disc_count(); ++k)
      if (!links_[k].empty()) rest_.steps[static_cast<std::size_t>(k)] += done;
    flush_rest_sums();
  };
  try {
    for (int s = 0; s < n; ++s) {
      T mu2 = T(0);
      auto run = [&](auto kernel) {
        kernel.f = c.f.data();
        kernel.odd = c.odd.data();
        kernel.nf = nf;
        kernel.stride = c.stride;
        kernel.c = coefficients;
        kernel.gathers = uses_gathers(params_.indexed_access);
        kernel(c.links, c.links.pair.data(), c.links.saved.data(), threads(), parallel, s == 0,
               s + 1 == n, mu2, bad_nodes_);
      };
      with_model(forced, params_.collision == Collision::Bgk, [&](auto model) {
        using M = decltype(model);
        if (swapped_)
          run(CompactKernel<M, true, T>{});
        else
          run(CompactKernel<M, false, T>{});
      });
      ++done;
      c.ahead = true;
      max_u2_ = double(mu2);
      // A step that stops the call takes back the links it ran for the next one, which the dense
      // step would not have run.
      if (s + 1 < n && !last_step_sound())
        undo_links(c.links, c.f.data(), c.links.pair.data(), c.links.saved.data(), c.links.early,
                   static_cast<std::int32_t>(c.links.in.size()));
      swapped_ = !swapped_;
      ++step_;
      ++force_steps_;
      check_health(); // it reads the dense array (sync_dense) where the step went wrong
    }
  } catch (...) {
    settle();
    throw;
  }
  density_valid_ = false;
  settle();
}

template bool Lattice<float>::compact_eligible() const;
template bool Lattice<double>::compact_eligible() const;
template void Lattice<float>::build_compact();
template void Lattice<double>::build_compact();
template void Lattice<float>::compact_step(int);
template void Lattice<double>::compact_step(int);
template void Lattice<float>::copy_compact(bool) const;
template void Lattice<double>::copy_compact(bool) const;
template double Lattice<float>::compact_mass() const;
template double Lattice<double>::compact_mass() const;

} // namespace hf::lbm
