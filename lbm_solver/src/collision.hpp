// Collision of one node: BGK or TRT with Guo forcing, in registers, for the fused bulk kernel.
#pragma once
#include "hf/lbm/d2q9.hpp"
#include "hf/lbm/params.hpp"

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

// Relax f (pre-collision, in place) towards equilibrium. BGK is the TRT case omega- = omega+,
// so both share this code; returns rho and |u|^2 for the health
// check. The velocity includes half the force (Guo, Zheng & Shi 2002, Eq. 13); the source term is
// split into its symmetric and antisymmetric parts, each relaxed with its own rate.
template <bool Forced, typename T>
inline void collide(T (&f)[d2q9::q], const CollisionCoefficients<T>& c, T& rho_out, T& u2_out) {
  using namespace d2q9;
  const T rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
  T jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
  T jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
  if constexpr (Forced) {
    jx += T(0.5) * c.fx;
    jy += T(0.5) * c.fy;
  }
  const T inv_rho = T(1) / rho;
  const T ux = jx * inv_rho;
  const T uy = jy * inv_rho;
  const T uu = ux * ux + uy * uy;
  const T sym_force = T(1) - T(0.5) * c.omega_plus;
  const T anti_force = T(1) - T(0.5) * c.omega_minus;
  const T uf = Forced ? ux * c.fx + uy * c.fy : T(0);

  // Rest direction: symmetric only.
  {
    const T feq = T(w[0]) * rho * (T(1) - T(1.5) * uu);
    T src = T(0);
    if constexpr (Forced) src = T(w[0]) * (-T(3) * uf);
    f[0] += c.omega_plus * (feq - f[0]) + sym_force * src;
  }
#pragma GCC unroll 4
  for (int a = 1; a <= 4; ++a) {
    const int pa = a <= 2 ? a : a + 2; // 1, 2, 5, 6 and their opposites 3, 4, 7, 8
    const int pb = opposite[pa];
    const T eu = T(ex[pa]) * ux + T(ey[pa]) * uy;
    const T wr = T(w[pa]) * rho;
    const T feq_sym = wr * (T(1) + T(4.5) * eu * eu - T(1.5) * uu);
    const T feq_anti = wr * T(3) * eu;
    const T f_sym = T(0.5) * (f[pa] + f[pb]);
    const T f_anti = T(0.5) * (f[pa] - f[pb]);
    T d_sym = c.omega_plus * (feq_sym - f_sym);
    T d_anti = c.omega_minus * (feq_anti - f_anti);
    if constexpr (Forced) {
      const T ef = T(ex[pa]) * c.fx + T(ey[pa]) * c.fy;
      d_sym += sym_force * T(w[pa]) * (T(9) * eu * ef - T(3) * uf);
      d_anti += anti_force * T(w[pa]) * T(3) * ef;
    }
    f[pa] += d_sym + d_anti;
    f[pb] += d_sym - d_anti;
  }
  rho_out = rho;
  u2_out = uu;
}

} // namespace hf::lbm
