// Circular Couette flow between a spinning disc and a fixed inverse disc (fluid inside a circle):
// curved walls, the moving-wall term, torque by momentum exchange and inverse discs together.
// Reference: torque per unit length on the inner cylinder T = 4 pi mu omega R1^2 R2^2 / (R2^2 -
// R1^2) (Landau & Lifshitz, Fluid Mechanics, section 18), velocity u_theta = A r + B / r. The
// viscosity mu = rho nu takes the fluid's mean density at the end: the spinning wall's term adds
// mass to the closed annulus (0.56 % over the run with Yu's walls, 0.09 % with staircase ones),
// and against rho0 that gain made up part of the torque's agreement.
#include "hf/lbm/lattice.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

using namespace hf::lbm;

struct Result {
  double torque_inner, torque_outer, expected, velocity_error;
};

Result circular_couette(bool interpolated) {
  LatticeParams p;
  p.nx = 48;
  p.ny = 48;
  p.collision = Collision::Trt;
  p.tau = 0.8;
  p.interpolated_walls = interpolated;
  const double r1 = 8.0, r2 = 20.0, omega = 0.003, c = 24.0;
  Lattice<double> lat(p);
  const int inner = lat.add_disc(Disc{c, c, 0.0, 0.0, omega, r1});
  const int outer = lat.add_disc(Disc{c, c, 0.0, 0.0, 0.0, r2, true});
  lat.step(12000); // (R2 - R1)^2 / nu = 1440 steps per viscous time
  lat.reset_forces();
  lat.step(1000);
  const double nu = (p.tau - 0.5) / 3.0;
  const double a = -omega * r1 * r1 / (r2 * r2 - r1 * r1),
               b = omega * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
  double num = 0.0, den = 0.0, mass = 0.0;
  int nodes = 0;
  for (int j = 0; j < p.ny; ++j)
    for (int i = 0; i < p.nx; ++i) {
      if (lat.kind(i, j) != NodeKind::Fluid) continue;
      mass += lat.density(i, j);
      ++nodes;
      const double x = i + 0.5 - c, y = j + 0.5 - c, r = std::hypot(x, y);
      const double ut = a * r + b / r;
      const auto u = lat.velocity(i, j);
      num += std::pow(u[0] + ut * y / r, 2) + std::pow(u[1] - ut * x / r, 2);
      den += ut * ut;
    }
  const double mu = mass / nodes * nu;
  const double expected = -4.0 * M_PI * mu * omega * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
  return {lat.torque(inner), lat.torque(outer), expected, std::sqrt(num / den)};
}

TEST(CircularCouette, TorqueAndProfile) {
  const Result yu = circular_couette(true);
  std::printf("circular Couette (Yu): torque inner %.6e outer %.6e expected %.6e (%.2f %%), "
              "velocity L2 error %.3e\n",
              yu.torque_inner, yu.torque_outer, yu.expected,
              100.0 * (yu.torque_inner / yu.expected - 1.0), yu.velocity_error);
  EXPECT_NEAR(yu.torque_inner, yu.expected, 0.02 * std::abs(yu.expected))
      << "torque on the spinning disc within 2 % of the analytic value";
  EXPECT_NEAR(yu.torque_outer, -yu.expected, 0.02 * std::abs(yu.expected))
      << "the fixed inverse disc takes the opposite torque within 2 %";
  EXPECT_LT(yu.velocity_error, 0.02) << "velocity profile A r + B / r within 2 % (L2)";
}

TEST(CircularCouette, YuMoreAccurateThanStaircase) {
  const Result yu = circular_couette(true);
  const Result stair = circular_couette(false);
  const double e_yu = std::abs(yu.torque_inner / yu.expected - 1.0);
  const double e_stair = std::abs(stair.torque_inner / stair.expected - 1.0);
  std::printf("torque error: Yu %.3f %%, staircase %.3f %%\n", 100 * e_yu, 100 * e_stair);
  EXPECT_GE(e_stair, 3.0 * e_yu) << "interpolated walls at least 3x more accurate (REFERENCES.md)";
}

} // namespace
