#include "hf/dem/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace hf::dem {

namespace {

// One degree of freedom: returns the new velocity; the tallies use the mid-kick velocity. The
// fluid force is f_fluid - drag v, its drag part taken at the new velocity (backward Euler), which
// is stable for any drag.
inline double kick_dof(double v, double f, double f_fluid, double drag, double inv_m,
                       double half_dt, double alpha, bool fixed, KickTally& t) {
  const double ft = f + f_fluid - drag * v;
  if (fixed) {
    t.constraint_work -= ft * v * half_dt;
    t.fluid_work += (f_fluid - drag * v) * v * half_dt;
    return v;
  }
  double fd = f + f_fluid;
  if (alpha > 0.0 && v != 0.0) {
    const double damp = alpha * std::abs(ft);
    fd -= std::copysign(damp, v);
    t.damping += damp * std::abs(v) * half_dt;
  }
  const double v_new = (v + fd * inv_m * half_dt) / (1.0 + drag * inv_m * half_dt);
  const double v_mid = 0.5 * (v + v_new);
  t.fluid_work += (f_fluid - drag * v_new) * v_mid * half_dt;
  return v_new;
}

} // namespace

void kick(Particles& p, double half_dt, double alpha, KickTally& tally) {
  const std::size_t n = p.size();
  KickTally t;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t fix = p.fixed[i];
    const double inv_m = 1.0 / p.m[i];
    p.vx[i] =
        kick_dof(p.vx[i], p.fx[i], p.fx_fluid[i], p.drag[i], inv_m, half_dt, alpha, fix & kFixX, t);
    p.vy[i] =
        kick_dof(p.vy[i], p.fy[i], p.fy_fluid[i], p.drag[i], inv_m, half_dt, alpha, fix & kFixY, t);
    p.omega[i] = kick_dof(p.omega[i], p.tq[i], p.tq_fluid[i], p.drag_rotation[i],
                          1.0 / p.inertia[i], half_dt, alpha, fix & kFixRotation, t);
  }
  tally.damping += t.damping;
  tally.fluid_work += t.fluid_work;
  tally.constraint_work += t.constraint_work;
}

double drift(Particles& p, double dt, const double* x_ref, const double* y_ref) {
  const std::size_t n = p.size();
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict th = p.theta.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict w = p.omega.data();
  double max_d2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] += vx[i] * dt;
    y[i] += vy[i] * dt;
    th[i] += w[i] * dt;
    const double dx = x[i] - x_ref[i], dy = y[i] - y_ref[i];
    max_d2 = std::max(max_d2, dx * dx + dy * dy);
  }
  return max_d2;
}

} // namespace hf::dem
