// The bulk pass: one fused stream and collide over the per-row runs of fluid nodes, in place in
// the single population array (the AA pattern of Bailey et al. 2009). No per-node type test in
// the arithmetic: boundaries have already written the slots the fluid nodes read for solid and
// ghost neighbours, and the runs are widened to whole vectors over non-fluid nodes (rebuild_runs),
// whose lanes only the health check leaves out.
#include "hf/lbm/lattice.hpp"
#include "hf/lbm/two_ended_split.hpp"

#include "collision.hpp"
#include "vec512.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace hf::lbm {

static_assert(static_cast<int>(NodeKind::Fluid) == 0, "the bulk pass takes kind 0 for fluid");

namespace {

template <typename M, bool StoreDensity, typename T> struct BulkKernel {
  const T* src[d2q9::q]; // src[a][x]: what arrives at x in direction a
  T* dst[d2q9::q];       // dst[a][x]: where x's post-collision value of direction a goes
  T* density;     // written only when StoreDensity: the moving-wall term of the links reads it
  // Node kinds, 0 at fluid nodes (NodeKind::Fluid): a widened run's other lanes are not checked.
  const std::uint8_t* kind;
  CollisionCoefficients<T> c;

  // Stream and collide the nodes [begin, end) of one row; returns the row's max |u|^2 and the
  // count of nodes whose density is not a positive normal number (bad_node). src and dst alias, but
  // each node reads and writes the same nine slots and no other node touches them (that is the AA
  // pattern), so the iterations are independent.
  template <bool Widened>
  void operator()(std::ptrdiff_t begin, std::ptrdiff_t end, T& max_u2, std::int64_t& bad) const {
    using namespace d2q9;
    // Local copies: the pointer arrays must not look as if the stores below could change them.
    const T* s[q];
    T* d[q];
    for (int a = 0; a < q; ++a) {
      s[a] = src[a];
      d[a] = dst[a];
    }
    T* const rho_out = density;
    const std::uint8_t* const node_kind = kind;
    const CollisionCoefficients<T> cc = c; // else reloaded every iteration, past the stores
    T mu2 = max_u2;
    std::int64_t nbad = 0;
    // One node: collide and store; rho and |u|^2 for the health check.
    auto node = [&](std::ptrdiff_t x, T& rho, T& u2) {
      T fx[q];
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a) fx[a] = s[a][x];
      collide<M>(fx, cc, rho, u2);
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a) d[a][x] = fx[a];
      if constexpr (StoreDensity) rho_out[x] = rho;
    };
    if constexpr (Widened) {
      // The kinds first, as values of T, a chunk at a time: read as bytes in the loop below they
      // made the compiler take 64 nodes an iteration, spilling its registers, and leave up to
      // 63 nodes of every run to a scalar loop.
      constexpr std::ptrdiff_t chunk = 256;
      for (std::ptrdiff_t x0 = begin; x0 < end; x0 += chunk) {
        const std::ptrdiff_t n = std::min(chunk, end - x0);
        alignas(64) T fluid[chunk];
        for (std::ptrdiff_t l = 0; l < n; ++l) fluid[l] = node_kind[x0 + l] == 0 ? T(1) : T(0);
#pragma omp simd reduction(max : mu2) reduction(+ : nbad)
        for (std::ptrdiff_t l = 0; l < n; ++l) {
          T rho, u2;
          node(x0 + l, rho, u2);
          const bool counted = fluid[l] != T(0);
          mu2 = std::max(mu2, counted ? u2 : T(0));
          nbad += counted & bad_node(rho);
        }
      }
    } else {
#pragma omp simd reduction(max : mu2) reduction(+ : nbad)
      for (std::ptrdiff_t x = begin; x < end; ++x) {
        T rho, u2;
        node(x, rho, u2);
        mu2 = std::max(mu2, u2);
        nbad += bad_node(rho);
      }
    }
    max_u2 = mu2;
    bad += nbad;
  }

#if defined(__AVX512F__)
  // The same pass for the phase in which the directions with an x component read one node before
  // or after the vector and write one node on (the odd AA step). There the loop above loads and
  // stores across cache lines, and its step took 1.3 to 1.7 times the other (bench cavity, 384^2
  // and 1024^2). Here each such direction is loaded from the two aligned vectors it spans and
  // its lanes shifted in registers, and stored shifted, with the vector before, by aligned
  // stores. The nodes [begin, end) are whole aligned vectors (rebuild_runs); the memory written
  // is the loop's above, element for element. Flattened: left to itself the compiler calls the
  // forced collision once per vector.
  // Each direction's loads are fetched fetch_ahead nodes on: they come from three rows, and the
  // stores go to a fourth, more streams than the hardware's prefetchers kept up with. Bench cavity
  // 1024^2, runs in turn, three pairs: on two threads double 0.826-0.854 of the ceiling against
  // 0.714-0.735, float 0.596-0.626 against 0.561-0.615; on one thread double 0.958-0.998
  // against 0.888-0.916, float 0.821-0.829 against 0.729-0.752. At 4096^2 the same within the
  // noise (two pairs); borehole_small's LBM compute 2.97-3.36 s against 2.96-3.42 s (four pairs).
  // Fetching in the other phase too (the compiler's loop, one stream per array) was slower.
  static constexpr std::ptrdiff_t fetch_ahead = 256;
  template <bool Widened>
  [[gnu::flatten]] void shifted(std::ptrdiff_t begin, std::ptrdiff_t end, T& max_u2, std::int64_t& bad) const {
    using namespace d2q9;
    using V = Vec512<T>;
    using Mask = typename V::Mask;
    constexpr int w = V::lanes;
    constexpr Mask all = Mask(~Mask(0)), first = 1, last = Mask(Mask(1) << (w - 1));
    // Aligned bases: src[a][x] = in[a][x - ex[a]] and dst[a][x] = out[a][x + ex[a]].
    const T* in[q];
    T* out[q];
    for (int a = 0; a < q; ++a) {
      in[a] = src[a] + ex[a];
      out[a] = dst[a] - ex[a];
    }
    const CollisionCoefficients<V> cv = broadcast(c);
    V mu2(max_u2);
    std::int64_t nbad = 0;
    V prev[q]; // the x directions' values of the vector before, for the stores
    auto node_vector = [&](std::ptrdiff_t x, auto first_vector) {
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a)
        _mm_prefetch(reinterpret_cast<const char*>(in[a] + x + fetch_ahead), _MM_HINT_T0);
      V f[q];
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a) {
        if (ex[a] > 0)
          f[a] = shift_in<w - 1>(V::load(in[a] + x - w), V::load(in[a] + x));
        else if (ex[a] < 0)
          f[a] = shift_in<1>(V::load(in[a] + x), V::load(in[a] + x + w));
        else
          f[a] = V::load(in[a] + x);
      }
      const Mask counted = Widened ? zero_byte_lanes<T>(kind + x) : all;
      const V rho = collide_lanes<M>(f, cv, counted, mu2, nbad);
      // A value for x goes to x + ex: the aligned vector at x takes the last lane of the vector
      // before and the first lanes of this one (ex = 1), or the one at x - w the last lanes of the
      // vector before and the first of this one (ex = -1). The run's first vector writes only
      // its own lanes.
#pragma GCC unroll 9
      for (int a = 0; a < q; ++a) {
        if (ex[a] > 0) {
          if constexpr (first_vector)
            shift_in<w - 1>(f[a], f[a]).store(out[a] + x, Mask(all & ~first));
          else
            shift_in<w - 1>(prev[a], f[a]).store(out[a] + x);
          prev[a] = f[a];
        } else if (ex[a] < 0) {
          if constexpr (first_vector)
            shift_in<1>(f[a], f[a]).store(out[a] + x - w, last);
          else
            shift_in<1>(prev[a], f[a]).store(out[a] + x - w);
          prev[a] = f[a];
        } else {
          f[a].store(out[a] + x);
        }
      }
      if constexpr (StoreDensity) rho.store(density + x);
    };
    node_vector(begin, std::true_type{});
    for (std::ptrdiff_t x = begin + w; x < end; x += w) node_vector(x, std::false_type{});
    // The last vector's lanes that fall beyond it.
#pragma GCC unroll 9
    for (int a = 0; a < q; ++a) {
      if (ex[a] > 0)
        shift_in<w - 1>(prev[a], prev[a]).store(out[a] + end, first);
      else if (ex[a] < 0)
        shift_in<1>(prev[a], prev[a]).store(out[a] + end - w, Mask(all & ~last));
    }
    max_u2 = max_lane(mu2);
    bad += nbad;
  }
#endif
};

// `shifted`: the phase in which the x directions stream off the vector bounds. Each thread
// has its share of the rows, and one done early takes rows from the top of another's
// (two_ended_split.hpp).
template <typename Kernel, typename Runs>
void run_bulk(const Kernel& kernel, const Runs& runs, const std::vector<std::uint8_t>& widened,
              bool shifted, int ny, int threads, bool parallel, double& max_u2,
              std::int64_t& bad) {
  using T = std::remove_const_t<std::remove_pointer_t<decltype(kernel.density)>>;
  T mu2 = T(0);
  std::int64_t nbad = 0;
  TwoEndedSplit split(even_segments(ny, parallel ? threads : 1), 2);
#pragma omp parallel num_threads(threads) if (parallel) reduction(max : mu2) reduction(+ : nbad)
  split.run([&](std::int64_t j0, std::int64_t j1) {
    for (auto row = static_cast<std::size_t>(j0); row < static_cast<std::size_t>(j1); ++row) {
      for (const auto& run : runs[row]) {
#if defined(__AVX512F__)
        if (shifted) {
          if (widened[row])
            kernel.template shifted<true>(run.begin, run.end, mu2, nbad);
          else
            kernel.template shifted<false>(run.begin, run.end, mu2, nbad);
          continue;
        }
#else
        (void)shifted;
#endif
        if (widened[row])
          kernel.template operator()<true>(run.begin, run.end, mu2, nbad);
        else
          kernel.template operator()<false>(run.begin, run.end, mu2, nbad);
      }
    }
  });
  max_u2 = double(mu2);
  bad = nbad;
}

} // namespace

template <typename T> void Lattice<T>::stream_collide() {
  using namespace d2q9;
  sync_dense();
  compact_.current = false; // it writes the dense array, not through f()
  const bool parallel = std::int64_t(nx_) * ny_ >= min_parallel_nodes;
  const bool forced = params_.body_force[0] != 0.0 || params_.body_force[1] != 0.0;
  // Keep the density of every fluid node only when a disc surface moves (its wall term needs it).
  bool store = false;
  for (int k = 0; k < disc_count() && !store; ++k)
    store = pvx_[k] != 0.0 || pvy_[k] != 0.0 || pomega_[k] != 0.0;
  auto run = [&](auto kernel) {
    // Direction a arrives at x from x - e_a, in this phase's layout; it leaves in the next one's.
    for (int a = 0; a < q; ++a) {
      kernel.src[a] =
          pop_.data() + slot_offset(a, swapped_) - (ex[a] + ey[a] * std::ptrdiff_t(stride_));
      kernel.dst[a] = pop_.data() + slot_offset(a, !swapped_);
    }
    kernel.density = density_.data();
    kernel.kind = kind_.data();
    kernel.c = make_coefficients<T>(params_);
    run_bulk(kernel, runs_, row_widened_, swapped_, ny_, threads(), parallel, max_u2_, bad_nodes_);
  };
  with_model(forced, params_.collision == Collision::Bgk, [&](auto model) {
    using M = decltype(model);
    if (store)
      run(BulkKernel<M, true, T>{});
    else
      run(BulkKernel<M, false, T>{});
  });
  density_valid_ = store;
}

template void Lattice<float>::stream_collide();
template void Lattice<double>::stream_collide();

} // namespace hf::lbm
