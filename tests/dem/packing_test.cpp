// Packing generator: determinism, validity (radii in range, no overlap, inside the rectangle and
// outside the hole), and the reference paper's scene (REFERENCES.md, the seed's scene):
// 7317 discs within 2 %, radii 0.1 to 1, square of side 60.5 with a central hole.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "hf/dem/neighbor_grid.hpp"
#include "hf/dem/packing.hpp"
#include "hf/dem/simulation.hpp"

namespace hf::dem {
namespace {

void expect_valid(const Packing& pk, const PackingParams& pp) {
  for (std::size_t i = 0; i < pk.r.size(); ++i) {
    ASSERT_GE(pk.r[i], pp.r_min * (1.0 - 1e-12));
    ASSERT_LE(pk.r[i], pp.r_max * (1.0 + 1e-12));
    ASSERT_GE(pk.x[i] - pk.r[i], -1e-9);
    ASSERT_LE(pk.x[i] + pk.r[i], pp.width + 1e-9);
    ASSERT_GE(pk.y[i] - pk.r[i], -1e-9);
    ASSERT_LE(pk.y[i] + pk.r[i], pp.height + 1e-9);
    ASSERT_GE(std::hypot(pk.x[i] - pp.hole_x, pk.y[i] - pp.hole_y),
              pp.hole_radius + pk.r[i] - 1e-9);
  }
  // No overlap deeper than round-off: 1e-8 of the smaller radius.
  const Particles p = Particles::from_discs(pk.x, pk.y, pk.r, 1.0);
  std::vector<std::uint64_t> keys;
  find_close_pairs(p, 0.0, 0.0, keys);
  for (std::uint64_t k : keys) {
    const std::uint32_t i = static_cast<std::uint32_t>(k >> 32), j = static_cast<std::uint32_t>(k);
    const double d = std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i]);
    ASSERT_GT(d - p.r[i] - p.r[j], -1e-8 * std::min(p.r[i], p.r[j]));
  }
}

TEST(Packing, SameSeedSamePacking) {
  const PackingParams pp = borehole_rock_params(20.0, 2.0, 42);
  const Packing a = generate_packing(pp), b = generate_packing(pp);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.r, b.r);
  PackingParams other = pp;
  other.seed = 43;
  EXPECT_NE(generate_packing(other).x, a.x);
}

// The scene. Count: 7317 +- 2 %. Porosity: a dense random packing, between 0.05 and 0.20
// (the triangular lattice of equal discs has 0.093; a wide size range fills its gaps).
// Generation time: a few seconds at most (brief), checked at 5 s.
TEST(Packing, ReferenceScene) {
  const PackingParams pp = borehole_rock_params();
  EXPECT_DOUBLE_EQ(pp.width, 60.5);
  EXPECT_GE(0.5 * pp.width, 5.0 * pp.hole_radius); // boundary at least five hole radii away
  const auto t0 = std::chrono::steady_clock::now();
  const Packing pk = generate_packing(pp);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("scene: %zu discs, porosity %.4f, coordination %.3f, %.2f s\n", pk.x.size(),
              pk.porosity, pk.coordination, seconds);
  EXPECT_NEAR(static_cast<double>(pk.x.size()) / 7317.0, 1.0, 0.02);
  EXPECT_GT(pk.porosity, 0.05);
  EXPECT_LT(pk.porosity, 0.20);
  EXPECT_GT(pk.coordination, 3.0);
  EXPECT_LT(seconds, 5.0);
  expect_valid(pk, pp);

  // Bonded into a rock: every disc away from the boundary is held by a bond (a disc may sit in a
  // corner touching only the two walls that confine it).
  ContactLaw law;
  law.modulus = 1.0e4;
  System rock(Particles::from_discs(pk.x, pk.y, pk.r, 2.6), law);
  BondParams bp;
  bp.modulus = 1.0e4;
  bp.tensile_strength = 10.0;
  bp.shear_strength = 30.0;
  const std::size_t n_bonds = rock.bond_close_pairs(bp, 1e-3);
  std::vector<int> degree(pk.x.size(), 0);
  for (const Bond& b : rock.bonds()) {
    ++degree[b.i];
    ++degree[b.j];
  }
  long loose = 0, loose_inside = 0;
  for (std::size_t i = 0; i < pk.x.size(); ++i) {
    if (degree[i] > 0) continue;
    ++loose;
    const double to_boundary =
        std::min(std::min(pk.x[i], pp.width - pk.x[i]), std::min(pk.y[i], pp.height - pk.y[i]));
    if (to_boundary > pk.r[i] * (1.0 + 1e-9)) ++loose_inside;
  }
  std::printf("scene: %zu bonds, %.3f per disc, %ld discs without a bond (%ld off the boundary)\n",
              n_bonds, 2.0 * static_cast<double>(n_bonds) / static_cast<double>(pk.x.size()), loose,
              loose_inside);
  EXPECT_EQ(loose_inside, 0);
}

TEST(Packing, SmallScene) {
  const PackingParams pp = borehole_rock_params(25.0, 2.0, 1);
  const Packing pk = generate_packing(pp);
  std::printf("small scene: %zu discs, porosity %.4f, coordination %.3f\n", pk.x.size(),
              pk.porosity, pk.coordination);
  EXPECT_GE(pk.x.size(), 1000u);
  EXPECT_LE(pk.x.size(), 1500u);
  expect_valid(pk, pp);
}

// A rectangle 200 largest radii wide has obstacles only in its corners at first: points out of
// reach of two counted as failures and ended the fill after one disc, or none. Filled, it is as
// dense as a rectangle a sixteenth of its area (porosity 0.1966 against 0.2054; 0.01 allowed,
// 1126 and 18180 discs).
TEST(Packing, ALargeRectangleFillsAsASmallOneDoes) {
  PackingParams small, large;
  small.width = small.height = 50.0;
  small.r_min = 0.5;
  small.r_max = 1.0;
  large = small;
  large.width = large.height = 200.0;
  const Packing a = generate_packing(small), b = generate_packing(large);
  expect_valid(b, large);
  EXPECT_NEAR(b.porosity, a.porosity, 0.01);
  EXPECT_GT(double(b.r.size()), 15.0 * double(a.r.size()));
}

TEST(Packing, TriangularLatticePorosity) {
  // Reference: 1 - pi / (2 sqrt 3) for the infinite lattice; a finite block with its margins is
  // looser. Tolerance: coordination 6 in the bulk, so between 5 and 6.
  const Packing pk = triangular_lattice(40, 40, 0.5);
  EXPECT_GT(pk.coordination, 5.5);
  EXPECT_LT(pk.coordination, 6.0);
  EXPECT_GT(pk.porosity, 1.0 - M_PI / (2.0 * std::sqrt(3.0)));
}

TEST(Packing, CropToCircleForABrazilianDisc) {
  const Packing square = generate_packing(borehole_rock_params(20.0, 0.0, 2));
  const Packing disc = crop_to_circle(square, 10.0, 10.0, 9.0);
  ASSERT_GT(disc.x.size(), 0u);
  for (std::size_t i = 0; i < disc.x.size(); ++i)
    EXPECT_LE(std::hypot(disc.x[i] - 10.0, disc.y[i] - 10.0) + disc.r[i], 9.0);
  // Cropping cuts discs along the rim, so the disc is a little looser than the square.
  std::printf("Brazilian disc: %zu discs, porosity %.4f (square %.4f)\n", disc.x.size(),
              disc.porosity, square.porosity);
  EXPECT_GT(disc.porosity, square.porosity);
  EXPECT_LT(disc.porosity, 0.2);
}

} // namespace
} // namespace hf::dem
