#include "hf/dem/walls.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hf/errors.hpp"
#include "hf/number_text.hpp"

namespace hf::dem {

void Wall::validate() const {
  const double norm = std::hypot(nx, ny);
  if (std::abs(norm - 1.0) > 1e-9)
    throw UsageError("wall: the normal must be a unit vector (|n| = " + number_text(norm) + ")");
  if (!(kn >= 0.0) || !(friction >= 0.0)) throw UsageError("wall: kn and friction must be >= 0");
  if (mode == WallMode::Servo) {
    if (!(length > 0.0))
      throw UsageError("wall: a servo wall needs its loaded length > 0 (got " +
                       number_text(length) + ")");
    if (!(target_stress >= 0.0) || !(servo_gain >= 0.0))
      throw UsageError("wall: servo target_stress and servo_gain must be >= 0");
    if (!(max_speed > 0.0) || !std::isfinite(max_speed))
      throw UsageError("wall: a servo wall needs a finite max_speed > 0 (got " +
                       number_text(max_speed) + ")");
  }
}

namespace {

inline double distance(const Wall& w, double x, double y) {
  return (x - w.px) * w.nx + (y - w.py) * w.ny;
}

} // namespace

void build_wall_contacts(const Wall& w, const Particles& p, const ContactLaw& law, double skin,
                         std::vector<WallContact>& contacts) {
  std::vector<WallContact> fresh;
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (distance(w, p.x[i], p.y[i]) >= p.r[i] + skin) continue;
    const auto ui = static_cast<std::uint32_t>(i);
    while (k < contacts.size() && contacts[k].i < ui) ++k;
    if (k < contacts.size() && contacts[k].i == ui) {
      fresh.push_back(contacts[k]);
      continue;
    }
    const double kn = w.kn > 0.0 ? w.kn : law.normal_stiffness(p.r[i], p.r[i]);
    // The wall is immovable for the dashpot: the pair's reduced mass is the particle's.
    fresh.push_back(WallContact{ui, kn, kn * law.ks_over_kn,
                                2.0 * law.damping_ratio * std::sqrt(kn * p.m[i]), 0.0, 0.0, 0.0});
  }
  contacts.swap(fresh);
}

double add_wall_forces(Wall& w, std::vector<WallContact>& contacts, Particles& p, double dt,
                       double& boundary_work) {
  const double tx = -w.ny, ty = w.nx;
  double fwx = 0.0, fwy = 0.0, fn_sum = 0.0, dissipated = 0.0;
  for (WallContact& c : contacts) {
    const std::uint32_t i = c.i;
    const double delta = p.r[i] - distance(w, p.x[i], p.y[i]);
    const double rvx = p.vx[i] - w.vx, rvy = p.vy[i] - w.vy;
    const double vn = rvx * w.nx + rvy * w.ny;
    // The previous step's dashpot force acted around the previous full step (contact_law.cpp).
    dissipated += c.cn * c.vn_prev * 0.5 * (c.vn_prev + vn) * dt;
    if (delta <= 0.0) {
      c.xi = 0.0;
      c.fn = 0.0;
      c.vn_prev = 0.0;
      continue;
    }
    c.vn_prev = vn;
    // The contact point sits on the wall, at -(r - delta) n from the centre.
    const double arm = p.r[i] - delta;
    const double vt = rvx * tx + rvy * ty - p.omega[i] * arm;
    const double fn = c.kn * delta - c.cn * vn;
    double xi = c.xi + vt * dt;
    const double ft = coulomb_limited(c.ks, c.xi, xi, fn, w.friction, dissipated);
    c.xi = xi;
    c.fn = fn;
    const double fpx = fn * w.nx + ft * tx, fpy = fn * w.ny + ft * ty;
    p.fx[i] += fpx;
    p.fy[i] += fpy;
    p.tq[i] -= arm * ft;
    fwx -= fpx;
    fwy -= fpy;
    fn_sum += fn;
  }
  // Work of the wall over the step just moved: mean of the old and new force (trapezoid, as the
  // two half kicks), the wall's force on the particles being minus theirs on it.
  boundary_work -= 0.5 * ((w.force_x + fwx) * w.vx + (w.force_y + fwy) * w.vy) * dt;
  w.force_x = fwx;
  w.force_y = fwy;
  w.normal_stress = w.length > 0.0 ? fn_sum / w.length : 0.0;
  return dissipated;
}

// Fraction of the stress error closed per step by the automatic gain; the PFC manual (Itasca)
// suggests up to 0.5 for a quasi-static sample, less where the particles' inertia lags behind the
// wall.
constexpr double kServoRelaxation = 0.05;

void update_servo(Wall& w, const std::vector<WallContact>& contacts, double dt) {
  if (w.mode != WallMode::Servo) return;
  const double error = w.target_stress - w.normal_stress;
  double speed = 0.0;
  if (w.servo_gain > 0.0) {
    speed = w.servo_gain * error;
  } else {
    double k_sum = 0.0;
    for (const WallContact& c : contacts)
      if (c.fn > 0.0) k_sum += c.kn;
    // The PFC servo (Itasca): one step closes a fraction of the stress error with the touching
    // contacts' stiffness; a wall touching nothing advances at its speed limit.
    speed = k_sum > 0.0 ? kServoRelaxation * w.length * error / (k_sum * dt)
                        : std::copysign(w.max_speed, error);
  }
  speed = std::clamp(speed, -w.max_speed, w.max_speed);
  w.vx = speed * w.nx;
  w.vy = speed * w.ny;
}

double wall_contact_energy(const Wall& w, const std::vector<WallContact>& contacts,
                           const Particles& p) {
  double e = 0.0;
  for (const WallContact& c : contacts) {
    const double delta = p.r[c.i] - distance(w, p.x[c.i], p.y[c.i]);
    if (delta > 0.0) e += 0.5 * c.kn * delta * delta + 0.5 * c.ks * c.xi * c.xi;
  }
  return e;
}

} // namespace hf::dem
