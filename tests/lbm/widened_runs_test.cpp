// The bulk pass widens each row's runs of fluid to whole aligned vectors over the solid nodes
// beside them (geometry.cpp, rebuild_runs). The nodes it widens over compute in slots no fluid
// node reads, so the fluid must evolve exactly as if the runs were not widened, and their values
// must never reach the health check.
#include "hf/errors.hpp"
#include "hf/lbm/lattice.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

namespace {

using namespace hf::lbm;

constexpr int nx = 61,
              ny = 40; // nx not a multiple of the vector length: the shift moves the widening

// A moving, spinning disc, a fixed one and a block of solid mask, all shifted right by `shift`
// columns on a periodic lattice under a body force. The positions are multiples of 1/4 and stay in
// one binade, so every coordinate the lattice derives from them shifts exactly.
Lattice<double> scene(int shift) {
  LatticeParams p;
  p.nx = nx;
  p.ny = ny;
  p.tau = 0.7;
  p.collision = Collision::Trt;
  p.body_force = {2e-5, -1e-5};
  Lattice<double> lat(p);
  lat.add_disc(Disc{20.25 + shift, 20.25, 0.01, 0.004, 0.002, 5.3, false, Motion::Moving});
  lat.add_disc(Disc{40.5 + shift, 12.25, 0.0, 0.0, 0.0, 4.1});
  for (int j = 28; j < 34; ++j)
    for (int i = 5; i < 8; ++i) lat.set_solid(i + shift, j, true);
  return lat;
}

TEST(WidenedRuns, FluidEvolvesTheSameWhereverTheVectorsFall) {
  // Reference: the same scene three columns to the left. Exact equality, node by node.
  constexpr int shift = 3;
  Lattice<double> a = scene(0), b = scene(shift);
  for (int n : {1, 2, 3, 7, 20}) {
    a.step(n);
    b.step(n);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int k = (i + shift) % nx;
        ASSERT_EQ(a.kind(i, j), b.kind(k, j)) << i << ", " << j;
        ASSERT_EQ(a.density(i, j), b.density(k, j)) << i << ", " << j << " after " << n;
        ASSERT_EQ(a.velocity(i, j), b.velocity(k, j)) << i << ", " << j << " after " << n;
      }
    for (int d = 0; d < 2; ++d) {
      EXPECT_EQ(a.force(d), b.force(d)) << "disc " << d;
      EXPECT_EQ(a.torque(d), b.torque(d)) << "disc " << d;
    }
  }
  EXPECT_GT(a.health().max_mach, 0.0);
}

// A lattice at rest, 32 x 16, with the nodes `solid` set solid and the first of them holding a
// negative density: the bulk pass computes it, but it is not fluid and must not stop the run.
// Counted as fluid it would ("density not positive").
void expect_solid_left_out(const std::vector<std::array<int, 2>>& solid) {
  LatticeParams p;
  p.nx = 32;
  p.ny = 16;
  p.tau = 0.8;
  Lattice<double> lat(p);
  for (const auto& n : solid) lat.set_solid(n[0], n[1], true);
  lat.set_node_equilibrium(solid[0][0], solid[0][1], -10.0, 0.0, 0.0);
  EXPECT_NO_THROW(lat.step(6));
  EXPECT_EQ(lat.health().step, 6);
  EXPECT_NEAR(lat.total_mass(), double(lat.fluid_nodes()), 1e-9) << "the fluid stays at rest";
}

TEST(WidenedRuns, SolidNodesNeverReachTheHealthCheck) {
  // A solid node inside a fluid row: the row's runs are widened over it (column 13 is
  // mid-vector).
  expect_solid_left_out({{13, 7}});
}

TEST(WidenedRuns, AJoinedGapNeverReachesTheHealthCheck) {
  // Two runs of fluid that start and end on vector bounds, a vector of solid between them: the
  // runs are joined across the gap, which the bulk pass then computes (nothing in the row was
  // widened otherwise).
  constexpr int vector = 64 / sizeof(double);
  std::vector<std::array<int, 2>> gap{{vector + 3, 7}}; // the negative density, mid-gap
  for (int i = vector; i < 2 * vector; ++i)
    if (i != vector + 3) gap.push_back({i, 7});
  expect_solid_left_out(gap);
}

} // namespace
