#include "hf/dem/bonds.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hf/dem/neighbor_grid.hpp"
#include "hf/errors.hpp"
#include "hf/number_text.hpp"

namespace hf::dem {

void BondParams::validate() const {
  if (!(modulus > 0.0))
    throw UsageError("bonds: modulus must be > 0 (got " + number_text(modulus) + ")");
  if (!(ks_over_kn >= 0.0))
    throw UsageError("bonds: ks_over_kn must be >= 0 (got " + number_text(ks_over_kn) + ")");
  if (!(lambda > 0.0 && lambda <= 1.0))
    throw UsageError("bonds: lambda must be in (0, 1] (got " + number_text(lambda) + ")");
  if (!(tensile_strength > 0.0) || !(shear_strength > 0.0))
    throw UsageError("bonds: tensile_strength and shear_strength must be > 0 (got " +
                     number_text(tensile_strength) + ", " + number_text(shear_strength) + ")");
}

Bond make_bond(const Particles& p, const BondParams& params, std::uint32_t i, std::uint32_t j) {
  const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
  const double d = std::sqrt(dx * dx + dy * dy);
  if (!(d > 0.0))
    throw UsageError("bonds: particles " + std::to_string(i) + " and " + std::to_string(j) +
                     " share a centre");
  const double radius = params.lambda * std::min(p.r[i], p.r[j]);
  const double area = 2.0 * radius;
  const double second_moment = std::pow(2.0 * radius, 3) / 12.0;
  const double length = p.r[i] + p.r[j];
  const double kn = params.modulus * area / length;
  return Bond{i,
              j,
              kn,
              params.ks_over_kn * kn,
              params.modulus * second_moment / length,
              radius,
              d,
              dx / d,
              dy / d,
              p.theta[i],
              p.theta[j],
              params.tensile_strength,
              params.shear_strength};
}

std::vector<Bond> make_bonds(const Particles& p, const BondParams& params, double gap_tolerance) {
  params.validate();
  if (!(gap_tolerance >= 0.0))
    throw UsageError("bonds: gap tolerance must be >= 0 (got " + number_text(gap_tolerance) + ")");
  std::vector<Bond> bonds;
  for (const auto& [i, j] : pairs_within_gap(p, gap_tolerance))
    bonds.push_back(make_bond(p, params, i, j));
  return bonds;
}

namespace {

// The rotation of the bond line since set-up, from the rest and current directions:
// phi = 2 atan(t) with t = sin / (1 + cos). Intact bonds turn little, and for |t| < 0.1
// (|phi| < 0.2) the series to t^13 is exact to round-off (next term t^15 / 15 < 1e-16); larger
// rotations (a turning fragment) take atan2. The directions give phi only up to whole turns,
// while the discs' rotations ti, tj count them: of phi's values 2 pi apart, the line turns
// with its discs by the one nearest their mean rotation. Taken as it came, phi jumped by 2 pi
// when a bonded pair spun past half a turn, and the jump in the shear term broke the bond or
// blew the pair apart with no load on it.
inline double line_rotation(const Bond& b, double nx, double ny, double ti, double tj) {
  const double s = b.n0x * ny - b.n0y * nx, c = b.n0x * nx + b.n0y * ny;
  const double t = c > 0.0 ? s / (1.0 + c) : 1.0;
  double phi;
  if (std::abs(t) < 0.1) {
    const double t2 = t * t;
    const double series =
        1.0 + t2 * (-1.0 / 3 +
                    t2 * (1.0 / 5 +
                          t2 * (-1.0 / 7 + t2 * (1.0 / 9 + t2 * (-1.0 / 11 + t2 * (1.0 / 13))))));
    phi = 2.0 * t * series;
  } else {
    phi = std::atan2(s, c);
  }
  constexpr double turn = 2.0 * 3.14159265358979323846;
  const double turns = (0.5 * (ti + tj) - phi) / turn;
  return std::abs(turns) < 0.5 ? phi : phi + turn * std::round(turns);
}

} // namespace

BondState bond_state(const Bond& b, const Particles& p) {
  const double dx = p.x[b.j] - p.x[b.i], dy = p.y[b.j] - p.y[b.i];
  const double d = std::sqrt(dx * dx + dy * dy);
  const double ti = p.theta[b.i] - b.theta0_i, tj = p.theta[b.j] - b.theta0_j;
  const double phi = line_rotation(b, dx / d, dy / d, ti, tj);
  const double us = -(p.r[b.i] * (ti - phi) + p.r[b.j] * (tj - phi));
  BondState s;
  s.fn = b.kn * (b.d0 - d);
  s.fs = b.ks * us;
  s.m = b.kb * (tj - ti);
  s.energy = 0.5 * b.kn * (d - b.d0) * (d - b.d0) + 0.5 * b.ks * us * us +
             0.5 * b.kb * (tj - ti) * (tj - ti);
  const double area = 2.0 * b.radius;
  const double second_moment = area * area * area / 12.0;
  s.tensile_stress = -s.fn / area + std::abs(s.m) * b.radius / second_moment;
  s.shear_stress = std::abs(s.fs) / area;
  return s;
}

double add_bond_forces(std::vector<Bond>& bonds, Particles& p, double time,
                       std::vector<FractureEvent>& events) {
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict th = p.theta.data();
  const double* __restrict r = p.r.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict tq = p.tq.data();
  double released = 0.0;
  std::size_t n_broken = 0;
  for (Bond& b : bonds) {
    const std::uint32_t i = b.i, j = b.j;
    const double dx = x[j] - x[i], dy = y[j] - y[i];
    const double d = std::sqrt(dx * dx + dy * dy);
    const double inv_d = 1.0 / d;
    const double nx = dx * inv_d, ny = dy * inv_d;
    const double ti = th[i] - b.theta0_i, tj = th[j] - b.theta0_j;
    const double phi = line_rotation(b, nx, ny, ti, tj);
    // Potential U = kn (d - d0)^2 / 2 + ks us^2 / 2 + kb (tj - ti)^2 / 2, with us the relative
    // tangential displacement of the contact points; forces and torques are -grad U.
    const double us = -(r[i] * (ti - phi) + r[j] * (tj - phi));
    const double fn = b.kn * (b.d0 - d);
    const double fs = b.ks * us;
    const double mb = b.kb * (tj - ti);
    const double area = 2.0 * b.radius;
    const double tensile = -fn / area + std::abs(mb) * 6.0 / (area * area); // R / I = 6 / A^2
    const double shear = std::abs(fs) / area;
    const double t_ratio = tensile / b.tensile_strength, s_ratio = shear / b.shear_strength;
    if (t_ratio > 1.0 || s_ratio > 1.0) {
      const double energy = 0.5 * (fn * fn / b.kn + (b.ks > 0.0 ? fs * fs / b.ks : 0.0) +
                                   (b.kb > 0.0 ? mb * mb / b.kb : 0.0));
      const double gap_mid = r[i] + 0.5 * (d - r[i] - r[j]);
      events.push_back(FractureEvent{
          time, x[i] + nx * gap_mid, y[i] + ny * gap_mid, p.id[i], p.id[j], i, j,
          t_ratio >= s_ratio ? FractureMode::Tensile : FractureMode::Shear, energy, fn, fs, mb});
      released += energy;
      b.kn = 0.0; // marks the bond for removal below
      ++n_broken;
      continue;
    }
    const double ft = -fs * (r[i] + r[j]) * inv_d; // on j along t = (-ny, nx)
    const double fjx = fn * nx - ft * ny, fjy = fn * ny + ft * nx;
    fx[j] += fjx;
    fy[j] += fjy;
    fx[i] -= fjx;
    fy[i] -= fjy;
    tq[i] += fs * r[i] + mb;
    tq[j] += fs * r[j] - mb;
  }
  if (n_broken > 0)
    bonds.erase(
        std::remove_if(bonds.begin(), bonds.end(), [](const Bond& b) { return b.kn == 0.0; }),
        bonds.end());
  return released;
}

double bond_energy(const std::vector<Bond>& bonds, const Particles& p) {
  double e = 0.0;
  for (const Bond& b : bonds) e += bond_state(b, p).energy;
  return e;
}

} // namespace hf::dem
