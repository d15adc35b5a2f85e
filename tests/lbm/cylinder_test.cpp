// Flow past a cylinder, Schafer & Turek (1996) benchmark 2D-1 (REFERENCES.md): steady, Re = 20.
// Resolution: D = 20 lattice nodes (dx = 0.005), u_max = 0.0125 in lattice units (Mach 0.022,
// tau = 0.525), TRT Lambda = 3/16. The Mach number is kept low because the weakly compressible
// error grows as u^2: at u_max = 0.05 C_D comes out 1.0 % high, at 0.025 0.42 %, at 0.0125 0.30 %.
#include "hf/lbm/lattice.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

using namespace hf::lbm;

constexpr double cd_ref = 5.57953523384;
constexpr double cl_ref = 0.010618948146;
constexpr double dp_ref = 0.11752016697;

struct Coefficients {
  double cd, cl, dp;
};

// Pressure on the cylinder surface at (xs, y0), extrapolated quadratically along the row from the
// three fluid nodes outside it (step = -1 upstream, +1 downstream), averaged over the two rows
// either side of y0 (y0 lies halfway between them).
double surface_pressure(const Lattice<double>& lat, double xs, double y0, int step) {
  double sum = 0.0;
  for (int j : {static_cast<int>(y0) - 1, static_cast<int>(y0)}) {
    int i = static_cast<int>(std::floor(xs));
    while (lat.kind(i, j) != NodeKind::Fluid) i += step;
    double x[3], p[3];
    for (int m = 0; m < 3; ++m) {
      x[m] = i + 0.5 + m * step;
      p[m] = d2q9::cs2 * lat.density(i + m * step, j);
    }
    double value = 0.0;
    for (int m = 0; m < 3; ++m) {
      double l = 1.0;
      for (int n = 0; n < 3; ++n)
        if (n != m) l *= (xs - x[n]) / (x[m] - x[n]);
      value += l * p[m];
    }
    sum += value;
  }
  return 0.5 * sum;
}

Coefficients schaefer_turek(int d, bool interpolated) {
  const double u_max = 0.0125, u_mean = 2.0 / 3.0 * u_max;
  const double nu = u_mean * d / 20.0; // Re = U_mean D / nu = 20
  LatticeParams p;
  p.nx = 22 * d;
  p.ny = static_cast<int>(std::lround(4.1 * d));
  p.collision = Collision::Trt;
  p.tau = 0.5 + 3.0 * nu;
  p.interpolated_walls = interpolated;
  Lattice<double> lat(p);
  lat.set_boundary(Side::Left, {BoundaryKind::Velocity, {u_max, 0.0}, Profile::Parabolic});
  lat.set_boundary(Side::Right, {BoundaryKind::Pressure, {0.0, 0.0}, Profile::Uniform, 1.0});
  lat.set_boundary(Side::Bottom, {BoundaryKind::Wall});
  lat.set_boundary(Side::Top, {BoundaryKind::Wall});
  const double xc = 2.0 * d, yc = 2.0 * d, r = 0.5 * d;
  const int k = lat.add_disc(Disc{xc, yc, 0.0, 0.0, 0.0, r});
  // Start from the inflow profile everywhere so only the cylinder's wake has to develop.
  for (int j = 0; j < p.ny; ++j) {
    const double y = j + 0.5;
    for (int i = 0; i < p.nx; ++i)
      if (lat.kind(i, j) == NodeKind::Fluid)
        lat.set_node_equilibrium(i, j, 1.0, 4.0 * u_max * y * (p.ny - y) / (p.ny * p.ny), 0.0);
  }
  const double scale = 2.0 / (u_mean * u_mean * d);
  double cd_prev = 0.0;
  Coefficients c{};
  for (int block = 0; block < 200; ++block) {
    lat.reset_forces();
    lat.step(1000);
    c.cd = lat.force(k)[0] * scale;
    c.cl = lat.force(k)[1] * scale;
    if (block > 5 && std::abs(c.cd - cd_prev) < 1e-5 * std::abs(c.cd)) break;
    cd_prev = c.cd;
  }
  // Delta p in model units: lattice Delta p / U_mean^2 times the model's rho U_mean^2 = 0.04.
  const double dp = surface_pressure(lat, xc - r, yc, -1) - surface_pressure(lat, xc + r, yc, 1);
  c.dp = dp / (u_mean * u_mean) * 0.04;
  std::printf(
      "D=%d %s walls (%lld steps): C_D %.5f (%.3f %%), C_L %.6f (%.2f %%), dp %.5f (%.3f %%)\n", d,
      interpolated ? "Yu" : "staircase", static_cast<long long>(lat.time_step()), c.cd,
      100 * (c.cd / cd_ref - 1), c.cl, 100 * (c.cl / cl_ref - 1), c.dp, 100 * (c.dp / dp_ref - 1));
  return c;
}

// The Yu run is shared by both tests (about 1e5 steps on 440 x 82 nodes).
const Coefficients& yu_walls() {
  static const Coefficients c = schaefer_turek(20, true);
  return c;
}

TEST(SchaeferTurek2D1, YuWallsMatchReference) {
  const Coefficients& c = yu_walls();
  EXPECT_NEAR(c.cd, cd_ref, 0.01 * cd_ref) << "C_D within 1 % of 5.5795 (Schafer & Turek 1996)";
  EXPECT_NEAR(c.dp, dp_ref, 0.02 * dp_ref) << "Delta p within 2 % of 0.11752";
  EXPECT_NEAR(c.cl, cl_ref, 0.10 * cl_ref) << "C_L within 10 % of 0.010619";
}

TEST(SchaeferTurek2D1, YuThreeTimesMoreAccurateThanStaircase) {
  const double yu = std::abs(yu_walls().cd - cd_ref);
  const double staircase = std::abs(schaefer_turek(20, false).cd - cd_ref);
  // Interpolated bounce-back is second order on curved walls, staircase first (REFERENCES.md).
  EXPECT_GE(staircase, 3.0 * yu) << "Yu C_D error " << yu << " vs staircase " << staircase;
}

} // namespace
