// The links of a disc in motion, eight at a time in AVX-512 lanes: the arithmetic of the scalar
// loop in disc_links (curved_boundary.cpp), which derives each link's wall fraction (once
// the disc has moved), Yu et al.'s weights, the wall term and the momentum exchange every step, so
// that it is bound by its arithmetic, not its memory (as costly per link on a lattice that fits
// in L2). The link records and the populations are gathered, the values sent back scattered.
// Only with AVX-512F and VL (its 256-bit masked gathers); elsewhere disc_links' scalar loop.
#pragma once
#if defined(__AVX512F__) && defined(__AVX512VL__)
#include "hf/lbm/d2q9.hpp"
#include "hf/lbm/link_weights.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>

// GCC 12's AVX-512 intrinsics start from _mm512_undefined_*(), which -Wmaybe-uninitialized and
// -Wuninitialized take for an uninitialized read (GCC bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace hf::lbm {

// A disc's shift since its links were built (moved: not zero), its radius, velocity and angular
// velocity.
struct DiscMotion {
  double sx, sy, r, vx, vy, omega;
  bool inverse, moved;
};

namespace moved_links_detail {

template <typename T> __m512d gather(__mmask8 m, __m512i byte_offsets, const T* base) {
  if constexpr (sizeof(T) == 8)
    return _mm512_mask_i64gather_pd(_mm512_setzero_pd(), m, byte_offsets, base, 1);
  else
    return _mm512_cvtps_pd(_mm512_mask_i64gather_ps(_mm256_setzero_ps(), m, byte_offsets, base, 1));
}

template <typename T> void scatter(__mmask8 m, __m512i byte_offsets, T* base, __m512d v) {
  if constexpr (sizeof(T) == 8)
    _mm512_mask_i64scatter_pd(base, m, byte_offsets, v, 1);
  else
    _mm512_mask_i64scatter_ps(base, m, byte_offsets, _mm512_cvtpd_ps(v), 1);
}

template <typename T> __m512d gather_nodes(__mmask8 m, __m256i nodes, const T* base) {
  if constexpr (sizeof(T) == 8)
    return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), m, nodes, base, 8);
  else
    return _mm512_cvtps_pd(_mm256_mmask_i32gather_ps(_mm256_setzero_ps(), m, nodes, base, 4));
}

// Lane l of directions 1..8: table[l + 1].
template <typename Table> __m512d by_direction(const Table& table) {
  return _mm512_setr_pd(table[1], table[2], table[3], table[4], table[5], table[6], table[7],
                        table[8]);
}

} // namespace moved_links_detail

// Links [0, nl) of one disc, Link as in Lattice<T>; fa[a] the populations of direction a as the
// link pass sees them, density the fluid density of the last step; next_links [0, next_nl) the
// links of the disc that comes next, whose lines the last chunks fetch.
template <typename Link, typename T>
LinkSums moved_disc_links(const Link* links, std::size_t nl, T* const (&fa)[d2q9::q],
                          const T* density, const DiscMotion& d, double rho0,
                          const Link* next_links, std::size_t next_nl) {
  using namespace d2q9;
  using namespace moved_links_detail;
  static_assert(offsetof(Link, interpolated) == offsetof(Link, dir) + 1);
  // Population addresses as byte offsets from fa[0]: a lane's direction picks its array's.
  long long off[q], opp_off[q];
  for (int a = 0; a < q; ++a) {
    off[a] = reinterpret_cast<const char*>(fa[a]) - reinterpret_cast<const char*>(fa[0]);
    opp_off[a] =
        reinterpret_cast<const char*>(fa[opposite[a]]) - reinterpret_cast<const char*>(fa[0]);
  }
  const __m512i off_v =
      _mm512_setr_epi64(off[1], off[2], off[3], off[4], off[5], off[6], off[7], off[8]);
  const __m512i opp_v = _mm512_setr_epi64(opp_off[1], opp_off[2], opp_off[3], opp_off[4],
                                          opp_off[5], opp_off[6], opp_off[7], opp_off[8]);
  const __m512d ex_v = by_direction(ex), ey_v = by_direction(ey), w_v = by_direction(w);
  const __m256i record = _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                                            _mm256_set1_epi32(int(sizeof(Link))));
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d sx = _mm512_set1_pd(d.sx), sy = _mm512_set1_pd(d.sy);
  const __m512d r2 = _mm512_set1_pd(d.r * d.r), vx = _mm512_set1_pd(d.vx),
                vy = _mm512_set1_pd(d.vy), om = _mm512_set1_pd(d.omega);
  const __m512d six = _mm512_set1_pd(6.0), six_rho0 = _mm512_set1_pd(6.0 * rho0),
                two_rho0 = _mm512_set1_pd(2.0 * rho0);
  __m512d sfx = zero, sfy = zero, storque = zero, sxx = zero, sxy = zero, syy = zero, sr = zero;
  // What a chunk of eight links reads: its records, and the populations and densities they
  // point at. The loop fetches the next chunk before it works on this one, so that the gathers'
  // waits on the cache overlap the arithmetic: fetched in turn, most of the pass's samples in
  // borehole_small sat on the instructions after the gathers, and its LBM compute took 12.3 and
  // 12.5 s against 11.7 and 12.0 s now (alternating runs; the 1024^2 bench did not change).
  struct Chunk {
    __mmask8 m, yu;
    __m512i dir, at_target;
    __m512d ox, oy, delta, f_in, f_arrived, f_away, rho_w;
  };
  auto fetch = [&](std::size_t l) {
    Chunk c;
    c.m = nl - l >= 8 ? __mmask8(0xff) : __mmask8((1u << (nl - l)) - 1);
    const __mmask8 m = c.m;
    const char* rec = reinterpret_cast<const char*>(links + l);
    const __m256i none = _mm256_setzero_si256();
    const __m256i node =
        _mm256_mmask_i32gather_epi32(none, m, record, rec + offsetof(Link, node), 1);
    const __m256i target =
        _mm256_mmask_i32gather_epi32(none, m, record, rec + offsetof(Link, target), 1);
    const __m256i far = _mm256_mmask_i32gather_epi32(none, m, record, rec + offsetof(Link, far), 1);
    // dir and interpolated are the first two bytes of the word at dir.
    const __m256i flags =
        _mm256_mmask_i32gather_epi32(none, m, record, rec + offsetof(Link, dir), 1);
    c.yu = _mm256_mask_test_epi32_mask(m, flags, _mm256_set1_epi32(0xff00));
    c.dir = _mm512_cvtepi32_epi64(
        _mm256_sub_epi32(_mm256_and_si256(flags, _mm256_set1_epi32(0xff)), _mm256_set1_epi32(1)));
    c.ox = _mm512_mask_i32gather_pd(zero, m, record, rec + offsetof(Link, ox), 1);
    c.oy = _mm512_mask_i32gather_pd(zero, m, record, rec + offsetof(Link, oy), 1);
    c.delta =
        d.moved ? zero : _mm512_mask_i32gather_pd(zero, m, record, rec + offsetof(Link, delta), 1);
    c.rho_w = gather_nodes(m, node, density);
    const __m512i xf = _mm512_slli_epi64(_mm512_cvtepi32_epi64(node), sizeof(T) == 8 ? 3 : 2);
    const __m512i xff = _mm512_slli_epi64(_mm512_cvtepi32_epi64(far), sizeof(T) == 8 ? 3 : 2);
    const __m512i xt = _mm512_slli_epi64(_mm512_cvtepi32_epi64(target), sizeof(T) == 8 ? 3 : 2);
    const __m512i a_off = _mm512_permutexvar_epi64(c.dir, off_v);
    const __m512i b_off = _mm512_permutexvar_epi64(c.dir, opp_v);
    c.f_in = gather(m, _mm512_add_epi64(a_off, xf), fa[0]);
    c.f_arrived = gather(m, _mm512_add_epi64(a_off, xff), fa[0]);
    c.f_away = gather(m, _mm512_add_epi64(b_off, xf), fa[0]);
    c.at_target = _mm512_add_epi64(b_off, xt);
    return c;
  };
  Chunk next = fetch(0);
  for (std::size_t l = 0; l < nl; l += 8) {
    const Chunk c = next;
    if (l + 8 < nl) next = fetch(l + 8);
    // The lines of the fourth chunk ahead, into the next disc's links: in a profile of
    // borehole_small the pass's samples sat mostly on the population and density gathers. Bench
    // moving_discs, one thread, old and new binaries at once, one per core: the chunk after next
    // took it from 0.328 to 0.339 of the bulk rate at 400^2 (medians of four pairs, one of them
    // slower) and from 0.30 to 0.31 at 1024^2 (two pairs); the fourth chunk from 0.311 to 0.321
    // at 1024^2 (six pairs; the eighth, or into L2 only, no better); running on into the next
    // disc from 0.323 to 0.339 (six pairs, all six faster).
    for (std::size_t i = l + 32; i < std::min(nl + next_nl, l + 40); ++i) {
      const Link& link = i < nl ? links[i] : next_links[i - nl];
      const auto xf = static_cast<std::size_t>(link.node);
      __builtin_prefetch(fa[link.dir] + xf);
      __builtin_prefetch(fa[opposite[link.dir]] + xf);
      __builtin_prefetch(fa[link.dir] + static_cast<std::size_t>(link.far));
      __builtin_prefetch(density + xf);
    }
    const __mmask8 m = c.m, yu = c.yu;
    const __m512i dir = c.dir;
    const __m512d ox = c.ox, oy = c.oy;
    const __m512d e_x = _mm512_permutexvar_pd(dir, ex_v), e_y = _mm512_permutexvar_pd(dir, ey_v);
    const __m512d w_a = _mm512_permutexvar_pd(dir, w_v);
    // wall_fraction (link_geometry.hpp): the root in [0, 1] of |x_f + t e_a - x_c| = r.
    const __m512d fx = _mm512_sub_pd(ox, sx), fy = _mm512_sub_pd(oy, sy);
    const __m512d aa = _mm512_fmadd_pd(e_x, e_x, _mm512_mul_pd(e_y, e_y));
    const __m512d half_bb = _mm512_fmadd_pd(e_x, fx, _mm512_mul_pd(e_y, fy));
    const __m512d cc = _mm512_sub_pd(_mm512_fmadd_pd(fx, fx, _mm512_mul_pd(fy, fy)), r2);
    // (b^2 - 4 a c) with b = 2 half_bb is 4 (half_bb^2 - a c); its root is 2 root(...), and the
    // root over 2 a is root(...) / a: a is 1 or 2, so 1 / a is exact.
    const __m512d root = _mm512_sqrt_pd(
        _mm512_max_pd(zero, _mm512_fnmadd_pd(aa, cc, _mm512_mul_pd(half_bb, half_bb))));
    const __mmask8 axis = _mm512_cmp_pd_mask(aa, one, _CMP_EQ_OQ);
    const __m512d inv_aa = _mm512_mask_blend_pd(axis, _mm512_set1_pd(0.5), one);
    const __m512d t =
        d.inverse ? _mm512_mul_pd(_mm512_sub_pd(root, half_bb), inv_aa)
                  : _mm512_mul_pd(_mm512_sub_pd(zero, _mm512_add_pd(half_bb, root)), inv_aa);
    const __m512d delta = d.moved ? _mm512_min_pd(one, _mm512_max_pd(zero, t)) : c.delta;
    // link_weights (link_weights.hpp); plain bounce-back (no second fluid node) is 0, 1, 0, 1.
    const __m512d inv = _mm512_div_pd(one, _mm512_add_pd(one, delta));
    const __m512d w_arrived =
        _mm512_maskz_mov_pd(yu, _mm512_mul_pd(_mm512_sub_pd(one, delta), inv));
    const __m512d w_away = _mm512_maskz_mov_pd(yu, _mm512_mul_pd(delta, inv));
    const __m512d w_in = _mm512_mask_blend_pd(yu, one, w_away);
    const __m512d w_wall = _mm512_mask_blend_pd(yu, one, inv);
    // The cut point from the centre and the surface velocity there, v + omega x (x_w - x_c).
    const __m512d rx = _mm512_fmadd_pd(delta, e_x, fx), ry = _mm512_fmadd_pd(delta, e_y, fy);
    const __m512d uwx = _mm512_fnmadd_pd(om, ry, vx), uwy = _mm512_fmadd_pd(om, rx, vy);
    const __m512d eu = _mm512_fmadd_pd(e_x, uwx, _mm512_mul_pd(e_y, uwy));
    const __m512d rho_w = c.rho_w, f_in = c.f_in, f_arrived = c.f_arrived, f_away = c.f_away;
    const __m512d wall_term = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(six, w_a), rho_w), eu);
    // Yu et al. 2003 (the seed's Eq. 5), as in disc_links.
    __m512d f_out = _mm512_mul_pd(w_arrived, f_arrived);
    f_out = _mm512_fmadd_pd(w_in, f_in, f_out);
    f_out = _mm512_fmadd_pd(w_away, f_away, f_out);
    f_out = _mm512_fnmadd_pd(w_wall, wall_term, f_out);
    scatter(m, c.at_target, fa[0], f_out);
    // The seed's Eq. 6, less the reference pressure (see disc_links).
    const __m512d gauge = _mm512_fnmadd_pd(two_rho0, w_a, _mm512_add_pd(f_in, f_out));
    const __m512d lfx = _mm512_mul_pd(e_x, gauge), lfy = _mm512_mul_pd(e_y, gauge);
    sfx = _mm512_mask_add_pd(sfx, m, sfx, lfx);
    sfy = _mm512_mask_add_pd(sfy, m, sfy, lfy);
    storque =
        _mm512_mask_add_pd(storque, m, storque, _mm512_fmsub_pd(rx, lfy, _mm512_mul_pd(ry, lfx)));
    const __m512d cw = _mm512_mul_pd(_mm512_mul_pd(w_wall, six_rho0), w_a);
    const __m512d rxe = _mm512_fmsub_pd(rx, e_y, _mm512_mul_pd(ry, e_x));
    sxx = _mm512_mask_add_pd(sxx, m, sxx, _mm512_mul_pd(cw, _mm512_mul_pd(e_x, e_x)));
    sxy = _mm512_mask_add_pd(sxy, m, sxy, _mm512_mul_pd(cw, _mm512_mul_pd(e_x, e_y)));
    syy = _mm512_mask_add_pd(syy, m, syy, _mm512_mul_pd(cw, _mm512_mul_pd(e_y, e_y)));
    sr = _mm512_mask_add_pd(sr, m, sr, _mm512_mul_pd(cw, _mm512_mul_pd(rxe, rxe)));
  }
  LinkSums s;
  s.fx = _mm512_reduce_add_pd(sfx);
  s.fy = _mm512_reduce_add_pd(sfy);
  s.torque = _mm512_reduce_add_pd(storque);
  s.dxx = _mm512_reduce_add_pd(sxx);
  s.dxy = _mm512_reduce_add_pd(sxy);
  s.dyy = _mm512_reduce_add_pd(syy);
  s.dr = _mm512_reduce_add_pd(sr);
  return s;
}

} // namespace hf::lbm

#pragma GCC diagnostic pop
#endif
