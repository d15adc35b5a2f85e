// Plane Poiseuille and Couette flow between halfway bounce-back walls (REFERENCES.md, Lattice
// Boltzmann).
#include "hf/lbm/lattice.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

using hf::lbm::BoundaryKind;
using hf::lbm::Collision;
using hf::lbm::Lattice;
using hf::lbm::LatticeParams;
using hf::lbm::Profile;
using hf::lbm::Side;
using hf::lbm::SideBoundary;

// Run until the largest change of u_x over 100 steps falls below tol, then return the relative L2
// error of u_x(y) against the exact profile.
template <typename Profile>
double steady_error(Lattice<double>& lat, Profile exact, double tol = 1e-14) {
  std::vector<double> prev(lat.ny(), 0.0);
  for (int block = 0; block < 2000; ++block) {
    lat.step(100);
    double change = 0.0;
    for (int j = 0; j < lat.ny(); ++j) {
      const double u = lat.velocity(0, j)[0];
      change = std::max(change, std::abs(u - prev[j]));
      prev[j] = u;
    }
    if (change < tol) break;
  }
  double num = 0.0, den = 0.0;
  for (int j = 0; j < lat.ny(); ++j) {
    const double ue = exact(j + 0.5);
    num += (prev[j] - ue) * (prev[j] - ue);
    den += ue * ue;
  }
  return std::sqrt(num / den);
}

double poiseuille_error(Collision collision, double magic, int h) {
  LatticeParams p;
  p.nx = 3;
  p.ny = h;
  p.collision = collision;
  p.tau = 0.8;
  p.magic = magic;
  const double nu = (p.tau - 0.5) / 3.0;
  const double u_max = 0.01;
  const double g = 8.0 * nu * u_max / (h * h);
  p.body_force = {g, 0.0};
  Lattice<double> lat(p);
  lat.set_boundary(Side::Bottom, SideBoundary{BoundaryKind::Wall});
  lat.set_boundary(Side::Top, SideBoundary{BoundaryKind::Wall});
  // u(y) = g / (2 nu) y (H - y), walls at y = 0 and y = H (halfway between nodes).
  return steady_error(lat, [&](double y) { return g / (2.0 * nu) * y * (h - y); });
}

double order(double coarse, double fine) {
  return std::log2(coarse / fine);
}

void expect_second_order(Collision collision, double magic, const char* name) {
  const double e8 = poiseuille_error(collision, magic, 8);
  const double e16 = poiseuille_error(collision, magic, 16);
  const double e32 = poiseuille_error(collision, magic, 32);
  std::printf("%s Poiseuille L2 error H=8 %.3e, H=16 %.3e, H=32 %.3e, orders %.3f %.3f\n", name, e8,
              e16, e32, order(e8, e16), order(e16, e32));
  // Reference: halfway bounce-back is second order in the wall position (REFERENCES.md).
  EXPECT_GE(order(e8, e16), 1.9) << name << ": L2 order between H = 8 and 16 must be >= 1.9";
  EXPECT_GE(order(e16, e32), 1.9) << name << ": L2 order between H = 16 and 32 must be >= 1.9";
}

TEST(Poiseuille, BgkSecondOrder) {
  expect_second_order(Collision::Bgk, 0.0, "BGK tau=0.8");
}

TEST(Poiseuille, TrtSecondOrder) {
  expect_second_order(Collision::Trt, 0.25, "TRT Lambda=1/4 tau=0.8");
}

TEST(Poiseuille, TrtMagicExact) {
  // TRT with Lambda = 3/16 puts the bounce-back wall exactly halfway: exact to round-off.
  for (int h : {8, 17}) {
    const double e = poiseuille_error(Collision::Trt, 3.0 / 16.0, h);
    std::printf("TRT Lambda=3/16 Poiseuille H=%d L2 error %.3e\n", h, e);
    EXPECT_LT(e, 1e-11) << "TRT magic 3/16 must be exact to round-off (H = " << h << ")";
  }
}

double couette_error(Collision collision) {
  LatticeParams p;
  p.nx = 3;
  p.ny = 12;
  p.collision = collision;
  p.tau = 0.7;
  Lattice<double> lat(p);
  const double u_wall = 0.02;
  lat.set_boundary(Side::Bottom, SideBoundary{BoundaryKind::Wall});
  lat.set_boundary(Side::Top, SideBoundary{BoundaryKind::Wall, {u_wall, 0.0}});
  return steady_error(lat, [&](double y) { return u_wall * y / p.ny; });
}

TEST(Couette, ExactToRoundOff) {
  // A linear profile is reproduced exactly by moving halfway bounce-back (Ladd 1994).
  const double bgk = couette_error(Collision::Bgk);
  const double trt = couette_error(Collision::Trt);
  std::printf("Couette L2 error BGK %.3e, TRT %.3e\n", bgk, trt);
  EXPECT_LT(bgk, 1e-11) << "BGK Couette must be exact to round-off";
  EXPECT_LT(trt, 1e-11) << "TRT Couette must be exact to round-off";
}

TEST(PressureDrivenChannel, VerticalPressureSidesGiveParabola) {
  // Constant-pressure bottom and top, walls left and right: plane Poiseuille
  // flow with u_max = (Delta p / L) W^2 / (8 rho nu). Reference: REFERENCES.md, Poiseuille; 1 %
  // tolerance (the density varies by 0.6 % along the channel). Measured 0.19 % here, 0.74 % at
  // 32 nodes long (partly the entrance length) and 0.047 % at 128; by anti-bounce-back, which
  // missed the viscous stress of the sheared flow at the sides, 0.14, 11 and 1.2 %.
  LatticeParams p;
  p.nx = 16;
  p.ny = 64;
  p.collision = Collision::Trt;
  p.tau = 0.6;
  Lattice<double> lat(p);
  const double rho_in = 1.003, rho_out = 0.997;
  lat.set_boundary(Side::Bottom, {BoundaryKind::Pressure, {0.0, 0.0}, Profile::Uniform, rho_in});
  lat.set_boundary(Side::Top, {BoundaryKind::Pressure, {0.0, 0.0}, Profile::Uniform, rho_out});
  lat.set_boundary(Side::Left, {BoundaryKind::Wall});
  lat.set_boundary(Side::Right, {BoundaryKind::Wall});
  lat.step(20000);
  const double nu = (p.tau - 0.5) / 3.0, w = p.nx;
  const double gradient = hf::lbm::d2q9::cs2 * (rho_in - rho_out) / p.ny;
  const int j = p.ny / 2;
  const double rho = lat.density(p.nx / 2, j);
  double num = 0.0, den = 0.0;
  for (int i = 0; i < p.nx; ++i) {
    const double x = i + 0.5;
    const double exact = gradient / (2.0 * rho * nu) * x * (w - x);
    const double u = lat.velocity(i, j)[1];
    num += (u - exact) * (u - exact);
    den += exact * exact;
  }
  const double error = std::sqrt(num / den);
  std::printf("pressure-driven channel: L2 error of the mid-channel profile %.3e\n", error);
  EXPECT_LT(error, 0.01) << "parabolic profile within 1 % (L2)";
}

// Plane Couette flow between two sides at the same pressure: the side must keep the shear along
// it. By anti-bounce-back, which set the pair's viscous stress to zero there, a cross-flow of
// 13-15 % of the wall speed stood at every resolution; Zou & He's node keeps it (measured 6e-10 of
// the wall speed at 32 nodes across, round-off with periodic ends).
TEST(PressureSides, KeepTheShearAlongThem) {
  LatticeParams p;
  p.nx = 64;
  p.ny = 32;
  p.collision = Collision::Trt;
  p.tau = 0.8;
  Lattice<double> lat(p);
  const double u_wall = 0.01;
  lat.set_boundary(Side::Left, {BoundaryKind::Pressure, {0.0, 0.0}, Profile::Uniform, 1.0});
  lat.set_boundary(Side::Right, {BoundaryKind::Pressure, {0.0, 0.0}, Profile::Uniform, 1.0});
  lat.set_boundary(Side::Bottom, SideBoundary{BoundaryKind::Wall});
  lat.set_boundary(Side::Top, SideBoundary{BoundaryKind::Wall, {u_wall, 0.0}});
  lat.step(20000); // 6 viscous times H^2 / nu
  double num = 0.0, den = 0.0, cross = 0.0;
  for (int j = 0; j < p.ny; ++j)
    for (int i = 0; i < p.nx; ++i) {
      const auto u = lat.velocity(i, j);
      const double exact = u_wall * (j + 0.5) / p.ny;
      num += (u[0] - exact) * (u[0] - exact) + u[1] * u[1];
      den += exact * exact;
      cross = std::max(cross, std::abs(u[1]));
    }
  std::printf("Couette between pressure sides: L2 error %.3e, largest cross-flow %.3e of U\n",
              std::sqrt(num / den), cross / u_wall);
  EXPECT_LT(std::sqrt(num / den), 1e-6);
  EXPECT_LT(cross, 1e-6 * u_wall);
}

// A uniform flow leaving obliquely through two pressure sides, from two inlets: exact in the
// scheme. With no velocity along the side, as Zou & He's channel inlet sets it, it came out 97 %
// off at the sides (anti-bounce-back had it to round-off); the next node's tangential velocity
// keeps it (measured 1e-13 of the speed).
TEST(PressureSides, LetAnObliqueFlowThrough) {
  LatticeParams p;
  p.nx = 32;
  p.ny = 32;
  p.collision = Collision::Trt;
  p.tau = 0.8;
  Lattice<double> lat(p);
  const double u = 0.01, v = 0.006;
  for (int j = 0; j < p.ny; ++j)
    for (int i = 0; i < p.nx; ++i) lat.set_node_equilibrium(i, j, 1.0, u, v);
  lat.set_boundary(Side::Left, {BoundaryKind::Velocity, {u, v}});
  lat.set_boundary(Side::Bottom, {BoundaryKind::Velocity, {u, v}});
  lat.set_boundary(Side::Right, {BoundaryKind::Pressure, {0.0, 0.0}, Profile::Uniform, 1.0});
  lat.set_boundary(Side::Top, {BoundaryKind::Pressure, {0.0, 0.0}, Profile::Uniform, 1.0});
  lat.step(4000);
  double most = 0.0;
  for (int j = 0; j < p.ny; ++j)
    for (int i = 0; i < p.nx; ++i) {
      const auto w = lat.velocity(i, j);
      most = std::max(most, std::hypot(w[0] - u, w[1] - v));
    }
  std::printf("oblique flow through pressure sides: largest error %.3e of the speed\n",
              most / std::hypot(u, v));
  EXPECT_LT(most, 1e-9 * std::hypot(u, v));
}

// A channel driven by two pressure sides at a lattice Mach number of 1e-3: the pressure sits on
// the sides (halfway, as the walls do) and the profile converges at second order. By
// anti-bounce-back the profile was 5.4 % off at every resolution; by Zou & He's node alone, with
// the pressure on the first node, the gradient was L / (L - dx) of the nominal (first order).
double pressure_channel_error(int h, double& gradient_ratio) {
  LatticeParams p;
  p.nx = 2 * h;
  p.ny = h;
  p.collision = Collision::Trt;
  p.tau = 0.8;
  Lattice<double> lat(p);
  const double nu = (p.tau - 0.5) / 3.0, u_max = 1e-3;
  const double gradient = 8.0 * nu * u_max / (h * h); // -dp/dx
  const double drho = gradient * p.nx / hf::lbm::d2q9::cs2;
  lat.set_boundary(Side::Left, {BoundaryKind::Pressure, {0.0, 0.0}, Profile::Uniform, 1.0 + drho});
  lat.set_boundary(Side::Right, {BoundaryKind::Pressure, {0.0, 0.0}, Profile::Uniform, 1.0});
  lat.set_boundary(Side::Bottom, SideBoundary{BoundaryKind::Wall});
  lat.set_boundary(Side::Top, SideBoundary{BoundaryKind::Wall});
  lat.step(static_cast<int>(8.0 * h * h / nu)); // 8 viscous times
  const int mid = h;
  const double measured =
      hf::lbm::d2q9::cs2 * (lat.density(h / 2, h / 2) - lat.density(3 * h / 2, h / 2)) / h;
  gradient_ratio = measured / gradient;
  double num = 0.0, den = 0.0;
  for (int j = 0; j < h; ++j) {
    const double y = j + 0.5;
    const double exact = gradient / (2.0 * lat.density(mid, j) * nu) * y * (h - y);
    const double u = lat.velocity(mid, j)[0];
    num += (u - exact) * (u - exact);
    den += exact * exact;
  }
  return std::sqrt(num / den);
}

TEST(PressureSides, DriveAChannelAtSecondOrder) {
  double r8, r16, r32;
  const double e8 = pressure_channel_error(8, r8), e16 = pressure_channel_error(16, r16),
               e32 = pressure_channel_error(32, r32);
  std::printf("pressure-driven channel: L2 errors %.3e %.3e %.3e (orders %.2f %.2f), gradient / "
              "nominal %.6f %.6f %.6f\n",
              e8, e16, e32, std::log2(e8 / e16), std::log2(e16 / e32), r8, r16, r32);
  // Reference: REFERENCES.md, Poiseuille; second order as the walls give it (measured 2.15 and
  // 2.07 from 8 to 32 nodes across, the gradient within 3e-4 of the nominal).
  EXPECT_GE(std::log2(e16 / e32), 1.9);
  EXPECT_LT(e32, 2e-3);
  for (const double r : {r8, r16, r32}) EXPECT_NEAR(r, 1.0, 1e-3);
}

} // namespace
