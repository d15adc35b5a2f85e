// One 512-bit vector of T with the arithmetic the collision needs, so that the node-by-node
// collision (collision.hpp) runs unchanged on whole vectors, and the lane shifts with which the
// bulk pass streams along x from aligned loads. Only with AVX-512.
#pragma once
#if defined(__AVX512F__)
#include "collision.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>

namespace hf::lbm {

// GCC's vector types; the attribute must name a concrete element type.
template <typename T> struct RawVec512;
template <> struct RawVec512<double> { typedef double type __attribute__((vector_size(64))); };
template <> struct RawVec512<float> { typedef float type __attribute__((vector_size(64))); };

template <typename T> struct Vec512 {
  static constexpr int lanes = 64 / sizeof(T);
  using Raw = typename RawVec512<T>::type;
  using Mask = std::conditional_t<sizeof(T) == 8, __mmask8, __mmask16>;
  Raw v;

  Vec512() = default;
  Vec512(Raw r) : v(r) {}
  template <typename S, std::enable_if_t<std::is_arithmetic_v<S>, int> = 0>
  Vec512(S s) : v(Raw{} + T(s)) {} // every lane s

  static Vec512 load(const T* p) { return *reinterpret_cast<const Raw*>(p); } // p aligned
  void store(T* p) const { *reinterpret_cast<Raw*>(p) = v; }
  static Vec512 loadu(const T* p) {
    if constexpr (sizeof(T) == 8)
      return Raw(_mm512_loadu_pd(p));
    else
      return Raw(_mm512_loadu_ps(p));
  }
  void storeu(T* p) const {
    if constexpr (sizeof(T) == 8)
      _mm512_storeu_pd(p, __m512d(v));
    else
      _mm512_storeu_ps(p, __m512(v));
  }
  // The lanes set in m from p, the others from src; p is read only where m is set.
  static Vec512 load(const T* p, Mask m, Vec512 src) {
    if constexpr (sizeof(T) == 8)
      return Raw(_mm512_mask_loadu_pd(__m512d(src.v), m, p));
    else
      return Raw(_mm512_mask_loadu_ps(__m512(src.v), m, p));
  }
  // Store the lanes set in m only, at p aligned.
  void store(T* p, Mask m) const {
    if constexpr (sizeof(T) == 8)
      _mm512_mask_store_pd(p, m, __m512d(v));
    else
      _mm512_mask_store_ps(p, m, __m512(v));
  }

  friend Vec512 operator+(Vec512 a, Vec512 b) { return a.v + b.v; }
  friend Vec512 operator-(Vec512 a, Vec512 b) { return a.v - b.v; }
  friend Vec512 operator*(Vec512 a, Vec512 b) { return a.v * b.v; }
  friend Vec512 operator/(Vec512 a, Vec512 b) { return a.v / b.v; }
  Vec512 operator-() const { return -v; }
  // a b + c, rounded once.
  friend Vec512 fma(Vec512 a, Vec512 b, Vec512 c) {
    if constexpr (sizeof(T) == 8)
      return Raw(_mm512_fmadd_pd(__m512d(a.v), __m512d(b.v), __m512d(c.v)));
    else
      return Raw(_mm512_fmadd_ps(__m512(a.v), __m512(b.v), __m512(c.v)));
  }
  Vec512& operator+=(Vec512 b) {
    v += b.v;
    return *this;
  }
};

// Eight 32-bit indices from idx where m is set, zero elsewhere, with AVX-512F alone (the 256-bit
// masked load needs AVX-512VL, and GCC 12 warns on the cast from a 512-bit one, bug 105593).
inline __m256i half_indices(__mmask8 m, const std::int32_t* idx) {
  if (m == 0xff) return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx));
  alignas(32) std::int32_t live[8] = {};
  for (int i = 0; i < 8; ++i)
    if (m >> i & 1) live[i] = idx[i];
  return _mm256_load_si256(reinterpret_cast<const __m256i*>(live));
}
// base[idx[i]] in the lanes i set in m, src's lanes elsewhere; idx holds one 32-bit index a lane,
// read only where m is set.
template <typename T>
Vec512<T> gather_lanes(Vec512<T> src, typename Vec512<T>::Mask m, const std::int32_t* idx,
                       const T* base) {
  using Raw = typename Vec512<T>::Raw;
  if constexpr (sizeof(T) == 8)
    return Raw(_mm512_mask_i32gather_pd(__m512d(src.v), m, half_indices(m, idx), base, 8));
  else
    return Raw(
        _mm512_mask_i32gather_ps(__m512(src.v), m, _mm512_maskz_loadu_epi32(m, idx), base, 4));
}

// v's lanes set in m to base[idx[i]]; idx holds one 32-bit index a lane, read only where m is set.
template <typename T>
void scatter_lanes(Vec512<T> v, typename Vec512<T>::Mask m, const std::int32_t* idx, T* base) {
  if constexpr (sizeof(T) == 8)
    _mm512_mask_i32scatter_pd(base, m, half_indices(m, idx), __m512d(v.v), 8);
  else
    _mm512_mask_i32scatter_ps(base, m, _mm512_maskz_loadu_epi32(m, idx), __m512(v.v), 4);
}

// base[idx[i]] in every lane i, by scalar loads put together in registers: on the AMD EPYC (Zen
// 5) a gather costs more, and so do scalar loads into a buffer that a vector load then reads,
// since that load waits for the scalar stores before it to reach the cache.
inline __m128d two_lanes(const double* base, const std::int32_t* idx) {
  return _mm_loadh_pd(_mm_load_sd(base + idx[0]), base + idx[1]);
}
inline __m128 four_lanes(const float* base, const std::int32_t* idx) {
  const __m128 v = _mm_insert_ps(_mm_load_ss(base + idx[0]), _mm_load_ss(base + idx[1]), 0x10);
  return _mm_insert_ps(_mm_insert_ps(v, _mm_load_ss(base + idx[2]), 0x20),
                       _mm_load_ss(base + idx[3]), 0x30);
}
// GCC 12's casts and 256-bit inserts and extracts start from _mm*_undefined_*(), which
// -Wmaybe-uninitialized takes for an uninitialized read (GCC bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
template <typename T> Vec512<T> assemble_lanes(const std::int32_t* idx, const T* base) {
  using Raw = typename Vec512<T>::Raw;
  // Four 128-bit quarters, joined in a tree.
  __m128d q[4];
  for (int i = 0; i < 4; ++i) {
    if constexpr (sizeof(T) == 8)
      q[i] = two_lanes(base, idx + 2 * i);
    else
      q[i] = _mm_castps_pd(four_lanes(base, idx + 4 * i));
  }
  const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(q[0]), q[1], 1);
  const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(q[2]), q[3], 1);
  const __m512d v = _mm512_insertf64x4(_mm512_castpd256_pd512(lo), hi, 1);
  if constexpr (sizeof(T) == 8)
    return Raw(v);
  else
    return Raw(_mm512_castpd_ps(v));
}

// v's lane i to base[idx[i]] for every lane, by scalar stores from registers (the counterpart of
// assemble_lanes; a scatter costs more on the AMD EPYC).
template <typename T> void disperse_lanes(Vec512<T> v, const std::int32_t* idx, T* base) {
  __m512d all;
  if constexpr (sizeof(T) == 8)
    all = __m512d(v.v);
  else
    all = _mm512_castps_pd(__m512(v.v));
  const __m256d lo = _mm512_castpd512_pd256(all), hi = _mm512_extractf64x4_pd(all, 1);
  const __m128d q[4] = {_mm256_castpd256_pd128(lo), _mm256_extractf128_pd(lo, 1),
                        _mm256_castpd256_pd128(hi), _mm256_extractf128_pd(hi, 1)};
  for (int i = 0; i < 4; ++i) {
    if constexpr (sizeof(T) == 8) {
      _mm_store_sd(base + idx[2 * i], q[i]);
      _mm_storeh_pd(base + idx[2 * i + 1], q[i]);
    } else {
      const __m128 p = _mm_castpd_ps(q[i]);
      const std::int32_t* at = idx + 4 * i;
      _mm_store_ss(base + at[0], p);
      _mm_store_ss(base + at[1], _mm_movehdup_ps(p));
      _mm_store_ss(base + at[2], _mm_movehl_ps(p, p));
      _mm_store_ss(base + at[3], _mm_shuffle_ps(p, p, 3));
    }
  }
}
#pragma GCC diagnostic pop

// The lanes of (lo, hi) from lane S of lo on: shift_in<lanes - 1>(lo, hi) is lo's last lane then
// hi's first lanes; shift_in<1>(lo, hi) is lo's lanes from the second on then hi's first.
// valign with an immediate: no index vector to keep in a register, as the compiler's own
// shuffles would. The zero-masking form with every lane set is the plain instruction.
template <int S, typename T> Vec512<T> shift_in(Vec512<T> lo, Vec512<T> hi) {
  using Raw = typename Vec512<T>::Raw;
  if constexpr (sizeof(T) == 8)
    return Raw(_mm512_maskz_alignr_epi64(__mmask8(0xff), __m512i(hi.v), __m512i(lo.v), S));
  else
    return Raw(_mm512_maskz_alignr_epi32(__mmask16(0xffff), __m512i(hi.v), __m512i(lo.v), S));
}

// The first `count` lanes, or all of them when count reaches the vector's width.
template <typename T> typename Vec512<T>::Mask first_lanes(std::ptrdiff_t count) {
  using Mask = typename Vec512<T>::Mask;
  return count >= Vec512<T>::lanes ? Mask(~Mask(0)) : Mask((Mask(1) << count) - 1);
}

// Lanes whose density is not a positive normal number (bad_node in collision.hpp): one
// classification, 0xff being every class but that (NaN, zero, infinite, subnormal, negative);
// without AVX512DQ, which has it, two compares that NaN also fails.
template <typename T> typename Vec512<T>::Mask unsound_lanes(Vec512<T> rho) {
#if defined(__AVX512DQ__)
  if constexpr (sizeof(T) == 8)
    return _mm512_fpclass_pd_mask(__m512d(rho.v), 0xff);
  else
    return _mm512_fpclass_ps_mask(__m512(rho.v), 0xff);
#else
  const Vec512<T> least(std::numeric_limits<T>::min()), most(std::numeric_limits<T>::max());
  if constexpr (sizeof(T) == 8)
    return _mm512_cmp_pd_mask(__m512d(rho.v), __m512d(least.v), _CMP_NGE_UQ) |
           _mm512_cmp_pd_mask(__m512d(rho.v), __m512d(most.v), _CMP_NLE_UQ);
  else
    return _mm512_cmp_ps_mask(__m512(rho.v), __m512(least.v), _CMP_NGE_UQ) |
           _mm512_cmp_ps_mask(__m512(rho.v), __m512(most.v), _CMP_NLE_UQ);
#endif
}

// Lanes whose byte at p, one per lane, is 0. (The zero-masked widenings: GCC 12's plain ones
// start from an undefined vector, which -Wuninitialized takes for an uninitialized read.)
template <typename T> typename Vec512<T>::Mask zero_byte_lanes(const std::uint8_t* p) {
  if constexpr (sizeof(T) == 8)
    return _mm512_cmpeq_epi64_mask(
        _mm512_maskz_cvtepu8_epi64(0xff, _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))),
        _mm512_setzero_si512());
  else
    return _mm512_cmpeq_epi32_mask(
        _mm512_maskz_cvtepu8_epi32(0xffff, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p))),
        _mm512_setzero_si512());
}

// max(m, u2) lane by lane where sel is set, m elsewhere; a NaN in u2 keeps m, as std::max does.
template <typename T> Vec512<T> max_where(Vec512<T> m, typename Vec512<T>::Mask sel, Vec512<T> u2) {
  using Raw = typename Vec512<T>::Raw;
  if constexpr (sizeof(T) == 8)
    return Raw(_mm512_mask_max_pd(__m512d(m.v), sel, __m512d(u2.v), __m512d(m.v)));
  else
    return Raw(_mm512_mask_max_ps(__m512(m.v), sel, __m512(u2.v), __m512(m.v)));
}

template <typename T> T max_lane(Vec512<T> m) {
  T r = m.v[0];
  for (int l = 1; l < Vec512<T>::lanes; ++l) r = std::max(r, T(m.v[l]));
  return r;
}

// The collision's coefficients in every lane.
template <typename T>
CollisionCoefficients<Vec512<T>> broadcast(const CollisionCoefficients<T>& c) {
  using V = Vec512<T>;
  return {V(c.omega_plus), V(c.omega_minus), V(c.fx), V(c.fy)};
}

// collide() on a vector of nodes, which then rounds as the compiler's vector loops over
// collide() may not: the dense and the compact odd steps both use this one. Folds the lanes in
// `counted` into the health check (max |u|^2 and the count of bad nodes); returns the density.
template <typename M, typename T>
Vec512<T> collide_lanes(Vec512<T> (&f)[d2q9::q], const CollisionCoefficients<Vec512<T>>& c,
                        typename Vec512<T>::Mask counted, Vec512<T>& max_u2, std::int64_t& bad) {
  Vec512<T> rho, u2;
  collide<M>(f, c, rho, u2);
  max_u2 = max_where(max_u2, counted, u2);
  bad += __builtin_popcount(unsigned(counted & unsound_lanes(rho)));
  return rho;
}

} // namespace hf::lbm
#endif
