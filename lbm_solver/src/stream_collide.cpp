// The bulk pass: one fused pull-stream and collide over the per-row runs of fluid nodes, from the
// current population array into the next. No per-node type test: boundaries have already written
// the slots the fluid nodes pull from solid and ghost nodes.
#include "hf/lbm/lattice.hpp"

#include "collision.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cstddef>
#include <type_traits>

namespace hf::lbm {

namespace {

// Non-temporal store of one cache line: the next population array is not read again this step, so
// writing it around the cache saves the read-for-ownership (144 instead of 216 bytes per node
// update in double).
template <typename T> inline void stream_line(T* dst, const T* src) {
#if defined(__AVX512F__)
  if constexpr (sizeof(T) == 8)
    _mm512_stream_pd(reinterpret_cast<double*>(dst),
                     _mm512_loadu_pd(reinterpret_cast<const double*>(src)));
  else
    _mm512_stream_ps(reinterpret_cast<float*>(dst),
                     _mm512_loadu_ps(reinterpret_cast<const float*>(src)));
#elif defined(__AVX__)
  for (int h = 0; h < 2; ++h) {
    if constexpr (sizeof(T) == 8)
      _mm256_stream_pd(reinterpret_cast<double*>(dst) + 4 * h,
                       _mm256_loadu_pd(reinterpret_cast<const double*>(src) + 4 * h));
    else
      _mm256_stream_ps(reinterpret_cast<float*>(dst) + 8 * h,
                       _mm256_loadu_ps(reinterpret_cast<const float*>(src) + 8 * h));
  }
#else
  for (std::size_t v = 0; v < 64 / sizeof(T); ++v) dst[v] = src[v];
#endif
}

template <bool Forced, bool StoreDensity, typename T> struct BulkKernel {
  static constexpr std::ptrdiff_t line = 64 / sizeof(T); // nodes per cache line
  const T* src;
  T* dst;
  T* density; // written only when StoreDensity: the moving-wall term of the links reads it
  std::size_t n;
  std::ptrdiff_t stride;
  CollisionCoefficients<T> c;

  // Stream and collide the nodes [begin, end) of one row; returns the row's max |u|^2 and the
  // count of nodes whose density is not positive (NaN included). Whole aligned cache lines go
  // through a small buffer and non-temporal stores, the ragged ends through plain stores.
  void operator()(std::ptrdiff_t begin, std::ptrdiff_t end, T& max_u2, std::int64_t& bad) const {
    using namespace d2q9;
    const T* __restrict s[q];
    T* __restrict d[q];
    for (int a = 0; a < q; ++a) {
      // Pull: direction a arrives from the node at x - e_a.
      s[a] = src + static_cast<std::size_t>(a) * n - (ex[a] + ey[a] * stride);
      d[a] = dst + static_cast<std::size_t>(a) * n;
    }
    T mu2 = max_u2;
    std::int64_t nbad = 0;
    auto plain = [&](std::ptrdiff_t from, std::ptrdiff_t to) {
#pragma omp simd reduction(max : mu2) reduction(+ : nbad)
      for (std::ptrdiff_t x = from; x < to; ++x) {
        T fx[q];
#pragma GCC unroll 9
        for (int a = 0; a < q; ++a) fx[a] = s[a][x];
        T rho, u2;
        collide<Forced>(fx, c, rho, u2);
#pragma GCC unroll 9
        for (int a = 0; a < q; ++a) d[a][x] = fx[a];
        if constexpr (StoreDensity) density[x] = rho;
        mu2 = std::max(mu2, u2);
        nbad += !(rho > T(0));
      }
    };
    std::ptrdiff_t x = std::min(end, (begin + line - 1) / line * line);
    plain(begin, x);
    for (; x + line <= end; x += line) {
      alignas(64) T out[q][line];
      alignas(64) T out_rho[line];
#pragma omp simd reduction(max : mu2) reduction(+ : nbad)
      for (std::ptrdiff_t v = 0; v < line; ++v) {
        T fx[q];
#pragma GCC unroll 9
        for (int a = 0; a < q; ++a) fx[a] = s[a][x + v];
        T rho, u2;
        collide<Forced>(fx, c, rho, u2);
#pragma GCC unroll 9
        for (int a = 0; a < q; ++a) out[a][v] = fx[a];
        out_rho[v] = rho;
        mu2 = std::max(mu2, u2);
        nbad += !(rho > T(0));
      }
      for (int a = 0; a < q; ++a) stream_line(d[a] + x, out[a]);
      if constexpr (StoreDensity) stream_line(density + x, out_rho);
    }
    plain(x, end);
    max_u2 = mu2;
    bad += nbad;
  }
};

template <typename Kernel, typename Runs>
void run_bulk(const Kernel& kernel, const Runs& runs, int ny, int threads, bool parallel,
              double& max_u2, std::int64_t& bad) {
  using T = std::remove_const_t<std::remove_pointer_t<decltype(kernel.src)>>;
  T mu2 = T(0);
  std::int64_t nbad = 0;
#pragma omp parallel num_threads(threads) if (parallel) reduction(max : mu2) reduction(+ : nbad)
  {
#pragma omp for schedule(static) nowait
    for (int j = 0; j < ny; ++j)
      for (const auto& run : runs[static_cast<std::size_t>(j)])
        kernel(run.begin, run.end, mu2, nbad);
    _mm_sfence(); // each thread orders its non-temporal stores before the closing barrier
  }
  max_u2 = double(mu2);
  bad = nbad;
}

} // namespace

template <typename T> void Lattice<T>::stream_collide() {
  const CollisionCoefficients<T> c = make_coefficients<T>(params_);
  const T* src = pop_[cur_].data();
  T* dst = pop_[1 - cur_].data();
  const auto stride = static_cast<std::ptrdiff_t>(stride_);
  const bool parallel = std::int64_t(nx_) * ny_ >= min_parallel_nodes;
  const bool forced = params_.body_force[0] != 0.0 || params_.body_force[1] != 0.0;
  // Keep the density of every fluid node only when a disc surface moves (its wall term needs it).
  bool store = false;
  for (int k = 0; k < disc_count() && !store; ++k)
    store = pvx_[k] != 0.0 || pvy_[k] != 0.0 || pomega_[k] != 0.0;
  T* rho = density_.data();
  auto run = [&](auto kernel) {
    run_bulk(kernel, runs_, ny_, threads(), parallel, max_u2_, bad_nodes_);
  };
  if (forced && store)
    run(BulkKernel<true, true, T>{src, dst, rho, n_, stride, c});
  else if (forced)
    run(BulkKernel<true, false, T>{src, dst, rho, n_, stride, c});
  else if (store)
    run(BulkKernel<false, true, T>{src, dst, rho, n_, stride, c});
  else
    run(BulkKernel<false, false, T>{src, dst, rho, n_, stride, c});
  density_valid_ = store;
}

template void Lattice<float>::stream_collide();
template void Lattice<double>::stream_collide();

} // namespace hf::lbm
