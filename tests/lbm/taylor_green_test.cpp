// Taylor-Green vortex decay in a periodic box under diffusive scaling (REFERENCES.md, Lattice
// Boltzmann).
#include "hf/lbm/lattice.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace {

using hf::lbm::Collision;
using hf::lbm::Lattice;
using hf::lbm::LatticeParams;

struct Decayed {
  std::vector<double> ux, uy; // the lattice's velocity, node (i, j) at i + n j
  double error;               // relative L2 velocity error against the exact decay
  double speed;               // the exact peak speed at the end
};

// The vortex at t = 2 decay times 1 / (2 nu k^2) on an n x n box; the speed scales as 1 / n
// (Mach proportional to dx) and the step count as n^2.
template <typename T> Decayed taylor_green(Collision collision, int n) {
  LatticeParams p;
  p.nx = n;
  p.ny = n;
  p.collision = collision;
  p.tau = 0.8;
  const double nu = (p.tau - 0.5) / 3.0;
  const double u0 = 0.04 * 16.0 / n;
  const double k = 2.0 * M_PI / n;
  Lattice<T> lat(p);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = i + 0.5, y = j + 0.5;
      const double pr = -u0 * u0 / 4.0 * (std::cos(2 * k * x) + std::cos(2 * k * y));
      lat.set_node_equilibrium(i, j, 1.0 + 3.0 * pr, -u0 * std::cos(k * x) * std::sin(k * y),
                               u0 * std::sin(k * x) * std::cos(k * y));
    }
  const int steps = static_cast<int>(std::lround(2.0 / (2.0 * nu * k * k)));
  lat.step(steps);
  const double decay = std::exp(-2.0 * nu * k * k * steps);
  Decayed d;
  double num = 0.0, den = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = i + 0.5, y = j + 0.5;
      const double ux = -u0 * std::cos(k * x) * std::sin(k * y) * decay;
      const double uy = u0 * std::sin(k * x) * std::cos(k * y) * decay;
      const auto u = lat.velocity(i, j);
      d.ux.push_back(u[0]);
      d.uy.push_back(u[1]);
      num += (u[0] - ux) * (u[0] - ux) + (u[1] - uy) * (u[1] - uy);
      den += ux * ux + uy * uy;
    }
  d.error = std::sqrt(num / den);
  d.speed = u0 * decay;
  return d;
}

template <typename T> double taylor_green_error(Collision collision, int n) {
  return taylor_green<T>(collision, n).error;
}

template <typename T> void expect_second_order(Collision collision, const char* name) {
  const double e16 = taylor_green_error<T>(collision, 16);
  const double e32 = taylor_green_error<T>(collision, 32);
  const double e64 = taylor_green_error<T>(collision, 64);
  const double o1 = std::log2(e16 / e32), o2 = std::log2(e32 / e64);
  std::printf(
      "%s Taylor-Green L2 velocity error n=16 %.3e, n=32 %.3e, n=64 %.3e, orders %.3f %.3f\n", name,
      e16, e32, e64, o1, o2);
  // Reference: the velocity error is second order in dx under diffusive scaling (REFERENCES.md).
  EXPECT_GE(o1, 1.9) << name << ": velocity error order between n = 16 and 32 must be >= 1.9";
  EXPECT_GE(o2, 1.9) << name << ": velocity error order between n = 32 and 64 must be >= 1.9";
}

TEST(TaylorGreen, BgkDiffusiveScalingSecondOrder) {
  expect_second_order<double>(Collision::Bgk, "BGK double");
}

TEST(TaylorGreen, TrtDiffusiveScalingSecondOrder) {
  expect_second_order<double>(Collision::Trt, "TRT double");
}

TEST(TaylorGreen, FloatBuildMatchesDouble) {
  // The float kernels are the same code: at n = 32 the two fields agree node by node to the
  // float populations' resolution, far inside the scheme's own error (it compared only the two
  // error norms, which a field off by 3e-4 of the speed would have passed; measured 3.5e-5).
  const Decayed d = taylor_green<double>(Collision::Bgk, 32);
  const Decayed f = taylor_green<float>(Collision::Bgk, 32);
  double most = 0.0;
  for (std::size_t k = 0; k < d.ux.size(); ++k)
    most = std::max({most, std::abs(f.ux[k] - d.ux[k]), std::abs(f.uy[k] - d.uy[k])});
  std::printf("Taylor-Green n=32 error double %.4e, float %.4e; largest node difference %.3e of "
              "the speed\n",
              d.error, f.error, most / d.speed);
  EXPECT_LT(most, 2e-4 * d.speed) << "float and double fields within 2e-4 of the speed";
  EXPECT_NEAR(f.error, d.error, 0.05 * d.error) << "float error within 5 % of the double error";
}

} // namespace
