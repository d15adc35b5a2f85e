#include "hf/dem/contact_law.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hf/errors.hpp"
#include "hf/number_text.hpp"

namespace hf::dem {

double ContactLaw::normal_stiffness(double ri, double rj) const {
  if (modulus > 0.0) return modulus * 2.0 * std::min(ri, rj) / (ri + rj);
  return kn;
}

void ContactLaw::validate() const {
  if (!(modulus > 0.0) && !(kn > 0.0))
    throw UsageError(
        "contact law: give a positive normal stiffness kn or contact modulus (got kn = " +
        number_text(kn) + ", modulus = " + number_text(modulus) + ")");
  if (!(ks_over_kn >= 0.0))
    throw UsageError("contact law: ks_over_kn must be >= 0 (got " + number_text(ks_over_kn) + ")");
  if (!(damping_ratio >= 0.0 && damping_ratio < 1.0))
    throw UsageError("contact law: damping_ratio must be in [0, 1) (got " +
                     number_text(damping_ratio) + ")");
  if (!(friction >= 0.0))
    throw UsageError("contact law: friction must be >= 0 (got " + number_text(friction) + ")");
}

ContactPair make_contact_pair(const ContactLaw& law, const Particles& p, std::uint32_t i,
                              std::uint32_t j) {
  const double kn = law.normal_stiffness(p.r[i], p.r[j]);
  const double mstar = p.m[i] * p.m[j] / (p.m[i] + p.m[j]);
  return ContactPair{
      i, j, kn, kn * law.ks_over_kn, 2.0 * law.damping_ratio * std::sqrt(kn * mstar), 0.0, 0.0};
}

double add_contact_forces(std::vector<ContactPair>& pairs, Particles& p, double friction,
                          double dt) {
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict w = p.omega.data();
  const double* __restrict r = p.r.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict tq = p.tq.data();
  double dissipated = 0.0;
  for (ContactPair& c : pairs) {
    const std::uint32_t i = c.i, j = c.j;
    const double dx = x[j] - x[i], dy = y[j] - y[i];
    const double rs = r[i] + r[j];
    const double d2 = dx * dx + dy * dy;
    if (d2 >= rs * rs) {
      if (c.vn_prev != 0.0) {
        // The dashpot force of the last touching step still acted around it: account for it as
        // below, with this step's velocity.
        const double inv = 1.0 / std::sqrt(d2);
        const double vn = ((vx[j] - vx[i]) * dx + (vy[j] - vy[i]) * dy) * inv;
        dissipated += c.cn * c.vn_prev * 0.5 * (c.vn_prev + vn) * dt;
        c.vn_prev = 0.0;
      }
      c.xi = 0.0;
      continue;
    }
    const double d = std::sqrt(d2);
    const double inv_d = 1.0 / d;
    const double nx = dx * inv_d, ny = dy * inv_d;
    const double delta = rs - d;
    // Lever arms to the middle of the overlap: they add up to d, so angular momentum is kept.
    const double ai = r[i] - 0.5 * delta, aj = r[j] - 0.5 * delta;
    const double dvx = vx[j] - vx[i], dvy = vy[j] - vy[i];
    const double vn = dvx * nx + dvy * ny;
    // Tangent t = (-ny, nx); contact points move with v_i + w_i a_i t and v_j - w_j a_j t.
    const double vt = dvy * nx - dvx * ny - (w[i] * ai + w[j] * aj);
    const double fn = c.kn * delta - c.cn * vn; // on j along n, compression positive
    double xi = c.xi + vt * dt;
    // The previous step's dashpot force acted over two half kicks around the previous full step,
    // whose velocity is the mean of the previous and present mid-step ones.
    dissipated += c.cn * c.vn_prev * 0.5 * (c.vn_prev + vn) * dt;
    c.vn_prev = vn;
    const double ft = coulomb_limited(c.ks, c.xi, xi, fn, friction, dissipated);
    c.xi = xi;
    const double fjx = fn * nx - ft * ny, fjy = fn * ny + ft * nx;
    fx[j] += fjx;
    fy[j] += fjy;
    fx[i] -= fjx;
    fy[i] -= fjy;
    tq[i] -= ai * ft;
    tq[j] -= aj * ft;
  }
  return dissipated;
}

double contact_energy(const std::vector<ContactPair>& pairs, const Particles& p) {
  double e = 0.0;
  for (const ContactPair& c : pairs) {
    const double dx = p.x[c.j] - p.x[c.i], dy = p.y[c.j] - p.y[c.i];
    const double rs = p.r[c.i] + p.r[c.j];
    const double d2 = dx * dx + dy * dy;
    if (d2 >= rs * rs) continue;
    const double delta = rs - std::sqrt(d2);
    e += 0.5 * c.kn * delta * delta + 0.5 * c.ks * c.xi * c.xi;
  }
  return e;
}

} // namespace hf::dem
