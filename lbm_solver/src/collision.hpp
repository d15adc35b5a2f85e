// Collision of one node: BGK or TRT with Guo forcing, in registers, for the fused bulk kernel.
#pragma once
#include "hf/lbm/d2q9.hpp"
#include "hf/lbm/params.hpp"

#include <limits>

namespace hf::lbm {

template <typename T> struct CollisionCoefficients {
  T omega_plus;  // 1 / tau, relaxes the symmetric moments (viscosity)
  T omega_minus; // TRT: from the magic parameter; BGK: equal to omega_plus
  T fx, fy;      // body force per unit volume
};

template <typename T> CollisionCoefficients<T> make_coefficients(const LatticeParams& p) {
  const double tau_plus = p.tau;
  // TRT: Lambda = (tau+ - 1/2)(tau- - 1/2) (Ginzburg, Verhaeghe & d'Humieres 2008).
  const double tau_minus =
      p.collision == Collision::Trt ? 0.5 + p.magic / (tau_plus - 0.5) : tau_plus;
  return {T(1.0 / tau_plus), T(1.0 / tau_minus), T(p.body_force[0]), T(p.body_force[1])};
}

// The collision a kernel is compiled for: with Guo forcing or without, BGK (one rate, each
// direction relaxed to its own equilibrium, about a quarter fewer operations) or TRT.
template <bool Forced, bool Bgk> struct Model {
  static constexpr bool forced = Forced;
  static constexpr bool bgk = Bgk;
};

// run(Model<forced, bgk>{}), the flags made constants.
template <typename Run> void with_model(bool forced, bool bgk, Run&& run) {
  if (forced && bgk)
    run(Model<true, true>{});
  else if (forced)
    run(Model<true, false>{});
  else if (bgk)
    run(Model<false, true>{});
  else
    run(Model<false, false>{});
}

// e . v for a direction with integer components, written so a zero component costs nothing
// (0 * x cannot be folded away under IEEE rules).
template <int EX, int EY, typename T> constexpr T dot(T x, T y) {
  T r = T(0);
  if constexpr (EX != 0) r = EX > 0 ? x : -x;
  if constexpr (EY != 0) r = EX != 0 ? (EY > 0 ? r + y : r - y) : (EY > 0 ? y : -y);
  return r;
}

// Relax the pair of opposite directions (A, B = opposite of A) with velocity (EX, EY) for A.
template <int A, int B, int EX, int EY, typename M, typename T>
inline void relax_pair(T (&f)[d2q9::q], const CollisionCoefficients<T>& c, T wr, T base, T ux, T uy,
                       T uf) {
  constexpr double wa = d2q9::w[A];
  const T eu = dot<EX, EY>(ux, uy);
  if constexpr (M::bgk) {
    // f_eq = w rho (1 + 3 e.u + 4.5 (e.u)^2 - 1.5 u^2), and e_B = -e_A.
    T d_a = c.omega_plus * (wr * (base + eu * (T(3) + T(4.5) * eu)) - f[A]);
    T d_b = c.omega_plus * (wr * (base - eu * (T(3) - T(4.5) * eu)) - f[B]);
    if constexpr (M::forced) {
      // Guo et al. 2002: (1 - omega / 2) w (3 (e - u).F + 9 (e.u)(e.F)).
      const T ef = dot<EX, EY>(c.fx, c.fy);
      const T k = (T(1) - T(0.5) * c.omega_plus) * T(wa);
      const T common = T(9) * eu * ef - T(3) * uf;
      d_a += k * (common + T(3) * ef);
      d_b += k * (common - T(3) * ef);
    }
    f[A] += d_a;
    f[B] += d_b;
    return;
  }
  const T feq_sym = wr * (base + T(4.5) * eu * eu);
  const T feq_anti = T(3) * wr * eu;
  T d_sym = c.omega_plus * (feq_sym - T(0.5) * (f[A] + f[B]));
  T d_anti = c.omega_minus * (feq_anti - T(0.5) * (f[A] - f[B]));
  if constexpr (M::forced) {
    const T ef = dot<EX, EY>(c.fx, c.fy);
    d_sym += (T(1) - T(0.5) * c.omega_plus) * T(wa) * (T(9) * eu * ef - T(3) * uf);
    d_anti += (T(1) - T(0.5) * c.omega_minus) * T(3 * wa) * ef;
  }
  f[A] += d_sym + d_anti;
  f[B] += d_sym - d_anti;
}

// A node the health check must count: its density is not a positive normal number (NaN,
// infinite, zero, subnormal or negative). The velocity needs no test of its own: a density that
// passes is the sum of nine finite populations, its reciprocal is finite, so |u|^2 is finite or
// +inf, never NaN, and an overflow shows in the Mach check's max. One test in place of the three of
// density and velocity made the float bulk pass 1-3 % faster (SPEED_HISTORY.md). Branch-free, for
// the vector lanes of the bulk passes.
template <typename T> inline bool bad_node(T rho) {
  return !((rho >= std::numeric_limits<T>::min()) & (rho <= std::numeric_limits<T>::max()));
}

// Relax f (pre-collision, in place) towards equilibrium; returns rho and |u|^2 for the health
// check. The velocity includes half the force (Guo, Zheng & Shi 2002, Eq. 13). TRT splits each
// pair of directions and the source term into symmetric and antisymmetric parts, each relaxed
// with its own rate; BGK, the case omega- = omega+, relaxes each direction whole.
template <typename M, typename T>
inline void collide(T (&f)[d2q9::q], const CollisionCoefficients<T>& c, T& rho_out, T& u2_out) {
  using namespace d2q9;
  const T rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
  T jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
  T jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
  if constexpr (M::forced) {
    jx += T(0.5) * c.fx;
    jy += T(0.5) * c.fy;
  }
  const T inv_rho = T(1) / rho;
  const T ux = jx * inv_rho;
  const T uy = jy * inv_rho;
  const T uu = ux * ux + uy * uy;
  const T base = T(1) - T(1.5) * uu; // equilibrium terms shared by all directions
  const T uf = M::forced ? ux * c.fx + uy * c.fy : T(0);

  // Rest direction: symmetric only.
  T d0 = c.omega_plus * (T(w[0]) * rho * base - f[0]);
  if constexpr (M::forced) d0 += (T(1) - T(0.5) * c.omega_plus) * T(w[0]) * (-T(3) * uf);
  f[0] += d0;
  const T wr_axis = T(w[1]) * rho, wr_diag = T(w[5]) * rho;
  relax_pair<1, 3, 1, 0, M>(f, c, wr_axis, base, ux, uy, uf);
  relax_pair<2, 4, 0, 1, M>(f, c, wr_axis, base, ux, uy, uf);
  relax_pair<5, 7, 1, 1, M>(f, c, wr_diag, base, ux, uy, uf);
  relax_pair<6, 8, -1, 1, M>(f, c, wr_diag, base, ux, uy, uf);
  rho_out = rho;
  u2_out = uu;
}

} // namespace hf::lbm
