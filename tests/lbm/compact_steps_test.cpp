// Compact steps (LatticeParams::compact_steps): a scene whose geometry stays put and that is at
// most half fluid is stepped over its fluid nodes alone. The populations must come out bit for
// bit as with the dense rows, through every phase of the AA pattern and across calls of step().
#include "hf/errors.hpp"
#include "hf/lbm/lattice.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>

namespace {

using namespace hf::lbm;

// Both ways compact steps reach other nodes' slots, which must give the same values (in a build
// without AVX-512 both are scalar).
constexpr IndexedAccess both_accesses[] = {IndexedAccess::Gathers, IndexedAccess::Scalar};
const char* name(IndexedAccess access) {
  return access == IndexedAccess::Gathers ? "gathers" : "scalar";
}

// A TRT lattice (96 x 80 unless told), periodic with a body force or in a box of walls at rest,
// whose solid `place` puts down; in the box the fluid starts swirling.
template <typename T, typename Place>
Lattice<T> scene(bool compact, bool walled, Place&& place, int nx = 96, int ny = 80,
                 int threads = 0, double max_mach = 0.3,
                 IndexedAccess access = IndexedAccess::Auto) {
  LatticeParams p;
  p.indexed_access = access;
  p.nx = nx;
  p.ny = ny;
  p.threads = threads;
  p.max_mach = max_mach;
  p.tau = 0.7;
  p.collision = Collision::Trt;
  p.compact_steps = compact;
  if (!walled) p.body_force = {1e-5, -4e-6};
  Lattice<T> lat(p);
  if (walled)
    for (Side s : {Side::Left, Side::Right, Side::Bottom, Side::Top})
      lat.set_boundary(s, {BoundaryKind::Wall});
  place(lat);
  if (walled)
    for (int j = 0; j < p.ny; ++j)
      for (int i = 0; i < p.nx; ++i)
        if (lat.kind(i, j) == NodeKind::Fluid)
          lat.set_node_equilibrium(i, j, 1.0 + 0.01 * std::sin(0.3 * i), 0.02 * std::sin(0.2 * j),
                                   -0.02 * std::cos(0.15 * i));
  return lat;
}

// A random packing of solid squares leaving about 40 % fluid (checked below).
template <typename T>
Lattice<T> porous(bool compact, bool walled, IndexedAccess access = IndexedAccess::Auto) {
  return scene<T>(
      compact, walled,
      [](Lattice<T>& lat) {
        std::mt19937 rng(5);
        std::uniform_int_distribution<int> x(0, lat.nx() - 1), y(0, lat.ny() - 1), size(1, 4);
        for (int m = 0; m < 900; ++m) {
          const int i0 = x(rng), j0 = y(rng), w = size(rng);
          for (int j = j0; j < std::min(lat.ny(), j0 + w); ++j)
            for (int i = i0; i < std::min(lat.nx(), i0 + w); ++i) lat.set_solid(i, j, true);
        }
      },
      96, 80, 0, 0.3, access);
}

// A packing of fixed discs (curved walls, Yu et al. 2003 links) over about 40 % fluid.
template <typename T>
Lattice<T> packing(bool compact, bool walled, int nx = 96, int ny = 80, int threads = 0,
                   double max_mach = 0.3, IndexedAccess access = IndexedAccess::Auto) {
  return scene<T>(
      compact, walled,
      [](Lattice<T>& lat) {
        std::mt19937 rng(9);
        std::uniform_real_distribution<double> x(0.0, lat.nx()), y(0.0, lat.ny()), r(1.5, 5.0);
        while (double(lat.fluid_nodes()) / (lat.nx() * lat.ny()) > 0.4)
          lat.add_disc(Disc{x(rng), y(rng), 0, 0, 0, r(rng)});
      },
      nx, ny, threads, max_mach, access);
}

// The fluid nodes, the mass (read first, so from the compact array if the last call took compact
// steps) and every field of two lattices, exactly.
template <typename T> void expect_same_fluid(const Lattice<T>& a, const Lattice<T>& b) {
  ASSERT_EQ(a.total_mass(), b.total_mass());
  ASSERT_EQ(a.fluid_nodes(), b.fluid_nodes());
  for (int j = 0; j < b.ny(); ++j)
    for (int i = 0; i < b.nx(); ++i) {
      ASSERT_EQ(a.density(i, j), b.density(i, j)) << i << ", " << j;
      ASSERT_EQ(a.velocity(i, j), b.velocity(i, j)) << i << ", " << j;
    }
}

// Step both lattices by calls of odd and even lengths (both AA phases start and end a call) and
// compare every field and every disc's force, torque and drag, exactly.
template <typename T> void expect_same(Lattice<T>& compact, Lattice<T>& dense) {
  for (int n : {1, 2, 3, 1, 5, 4, 7}) {
    compact.reset_forces();
    dense.reset_forces();
    compact.step(n);
    dense.step(n);
    ASSERT_TRUE(compact.stepped_compact());
    ASSERT_FALSE(dense.stepped_compact());
    ASSERT_NO_FATAL_FAILURE(expect_same_fluid(compact, dense));
    // The calls end in both AA phases, so both steps' largest speeds are compared.
    ASSERT_EQ(compact.health().max_mach, dense.health().max_mach)
        << "after " << compact.time_step();
    for (int k = 0; k < dense.disc_count(); ++k) {
      ASSERT_EQ(compact.felt_fluid(k), dense.felt_fluid(k)) << "disc " << k;
      ASSERT_EQ(compact.force(k), dense.force(k)) << "disc " << k;
      ASSERT_EQ(compact.torque(k), dense.torque(k)) << "disc " << k;
      ASSERT_EQ(compact.drag(k), dense.drag(k)) << "disc " << k;
    }
  }
  EXPECT_EQ(compact.total_mass(), dense.total_mass());
  EXPECT_EQ(compact.health().max_mach, dense.health().max_mach);
  EXPECT_GT(dense.health().max_mach, 0.0); // the fluid moves
}

template <typename T> void expect_same_with_mask(bool walled) {
  for (IndexedAccess access : both_accesses) {
    SCOPED_TRACE(name(access));
    Lattice<T> compact = porous<T>(true, walled, access);
    Lattice<T> dense = porous<T>(false, walled);
    const double fluid = double(dense.fluid_nodes()) / (96.0 * 80.0);
    ASSERT_LT(fluid, 0.5) << "the scene must be eligible";
    ASSERT_GT(fluid, 0.2);
    expect_same(compact, dense);
  }
}

TEST(CompactSteps, PeriodicPorousFlowIsBitForBitTheDenseOne) {
  expect_same_with_mask<double>(false);
  expect_same_with_mask<float>(false);
}

TEST(CompactSteps, WalledBoxWithAMovingStartIsBitForBitTheDenseOne) {
  expect_same_with_mask<double>(true);
  expect_same_with_mask<float>(true);
}

// A walled box solid but for its first `count` nodes, row by row, of a 14-node-wide patch.
template <typename T> Lattice<T> patch(bool compact, int count, IndexedAccess access) {
  return scene<T>(
      compact, true,
      [count](Lattice<T>& lat) {
        for (int j = 0; j < lat.ny(); ++j)
          for (int i = 0; i < lat.nx(); ++i) lat.set_solid(i, j, true);
        for (int m = 0; m < count; ++m) lat.set_solid(2 + m % 14, 2 + m / 14, false);
      },
      40, 24, 0, 0.3, access);
}

// The odd steps go in whole vectors of 8 nodes in double, 16 in float, the last nodes of the
// list short of one through a buffer, and each direction's slots are padded to a whole cache
// line: fewer nodes than a vector, exactly one, or one more or less than a block of 64.
template <typename T> void expect_same_for_counts() {
  for (int count : {5, 15, 16, 17, 63, 64, 65, 129})
    for (IndexedAccess access : both_accesses) {
      SCOPED_TRACE(std::to_string(count) + " fluid nodes, " + name(access));
      Lattice<T> compact = patch<T>(true, count, access);
      Lattice<T> dense = patch<T>(false, count, access);
      ASSERT_EQ(dense.fluid_nodes(), count);
      expect_same(compact, dense);
    }
}

TEST(CompactSteps, AnyCountOfFluidNodesIsBitForBitTheDenseOne) {
  expect_same_for_counts<double>();
  expect_same_for_counts<float>();
}

template <typename T> void expect_same_with_discs(bool walled) {
  for (IndexedAccess access : both_accesses) {
    SCOPED_TRACE(name(access));
    Lattice<T> compact = packing<T>(true, walled, 96, 80, 0, 0.3, access);
    Lattice<T> dense = packing<T>(false, walled);
    ASSERT_GT(dense.disc_count(), 50);
    expect_same(compact, dense);
    int felt = 0;
    for (int k = 0; k < dense.disc_count(); ++k) felt += dense.felt_fluid(k);
    EXPECT_GT(felt, 20);
  }
}

TEST(CompactSteps, FixedDiscsGiveTheDenseFlowAndForcesBitForBit) {
  expect_same_with_discs<double>(false);
  expect_same_with_discs<float>(false);
  expect_same_with_discs<double>(true);
  expect_same_with_discs<float>(true);
}

// Threads share a compact step by parts of the node list, eight a thread, a thread done early
// taking parts of another's share, and a disc link whose two nodes fall to two parts runs before
// the others; 384 x 256 at 40 % fluid is past the lattice's threshold for threads (2^15 nodes),
// with parts of some 2 500 nodes on two threads and 1 600 on three.
template <typename T> void expect_same_on_threads() {
  for (int threads : {2, 3})
    for (IndexedAccess access : both_accesses) {
      SCOPED_TRACE(std::to_string(threads) + " " + name(access));
      Lattice<T> compact = packing<T>(true, false, 384, 256, threads, 0.3, access);
      Lattice<T> dense = packing<T>(false, false, 384, 256, threads);
      ASSERT_GT(dense.fluid_nodes(), Lattice<T>::min_parallel_nodes);
      expect_same(compact, dense);
    }
}

TEST(CompactSteps, FixedDiscsOnSeveralThreadsGiveTheDenseFlowBitForBit) {
  expect_same_on_threads<double>();
  expect_same_on_threads<float>();
}

TEST(CompactSteps, AWriteBetweenCallsReachesTheNextCall) {
  // Compact steps keep their copy of the populations from one call to the next while nothing
  // writes to the lattice; a node set between calls must be stepped from its new value.
  // A solid mask: setting a node keeps the compact lists (with discs, looking for closed pores
  // rebuilds their links, and the lists with them).
  for (IndexedAccess access : both_accesses) {
    SCOPED_TRACE(name(access));
    Lattice<double> compact = porous<double>(true, false, access);
    Lattice<double> dense = porous<double>(false, false);
    compact.step(3);
    dense.step(3);
    int set = 0;
    for (int i = 0; i < dense.nx() && set < 5; ++i)
      if (dense.kind(i, 40) == NodeKind::Fluid) {
        compact.set_node_equilibrium(i, 40, 1.02, 0.03, -0.01);
        dense.set_node_equilibrium(i, 40, 1.02, 0.03, -0.01);
        ++set;
      }
    ASSERT_EQ(set, 5);
    expect_same(compact, dense);
  }
}

TEST(CompactSteps, TheMassAfterACallIsTheDenseOneBitForBit) {
  // Compact steps leave their populations in their own array until something reads the dense
  // one; total_mass() adds them up there, in the dense sum's order, after calls that end in
  // either phase of the AA pattern.
  for (IndexedAccess access : both_accesses) {
    SCOPED_TRACE(name(access));
    Lattice<double> compact = porous<double>(true, false, access);
    Lattice<double> dense = porous<double>(false, false);
    for (int n : {1, 2, 1, 3}) {
      compact.step(n);
      dense.step(n);
      ASSERT_TRUE(compact.stepped_compact());
      ASSERT_EQ(compact.total_mass(), dense.total_mass()) << "after " << compact.time_step();
    }
    Lattice<float> packed = packing<float>(true, true, 96, 80, 0, 0.3, access);
    Lattice<float> rows = packing<float>(false, true);
    for (int n : {3, 1}) {
      packed.step(n);
      rows.step(n);
      ASSERT_TRUE(packed.stepped_compact());
      ASSERT_EQ(packed.total_mass(), rows.total_mass()) << "after " << packed.time_step();
    }
  }
}

TEST(CompactSteps, AGeometryChangeBetweenCallsStartsFromTheLatestFluid) {
  // Between calls the fluid is in the compact array alone; a new solid node, a side turned to a
  // wall, a new disc, a disc at rest given a new radius, or one moved, makes the next call build
  // new lists (or take dense steps), from the fluid as the last call left it.
  for (IndexedAccess access : both_accesses) {
    SCOPED_TRACE(name(access));
    Lattice<double> compact = porous<double>(true, false, access);
    Lattice<double> dense = porous<double>(false, false);
    for (Lattice<double>* lat : {&compact, &dense}) {
      lat->step(3);
      for (int i = 10; i < 20; ++i) lat->set_solid(i, 41, true);
    }
    expect_same(compact, dense);
    for (Lattice<double>* lat : {&compact, &dense}) {
      lat->step(2);
      lat->set_boundary(Side::Top, {BoundaryKind::Wall});
    }
    expect_same(compact, dense);
    Lattice<double> discs = packing<double>(true, false, 96, 80, 0, 0.3, access);
    Lattice<double> rows = packing<double>(false, false);
    for (Lattice<double>* lat : {&discs, &rows}) {
      lat->step(5);
      lat->add_disc(Disc{30.5, 20.5, 0, 0, 0, 3.0});
    }
    expect_same(discs, rows);
    // A radius a little larger changes no node's side, only the links: the next call is compact,
    // over new lists.
    for (Lattice<double>* lat : {&discs, &rows}) {
      lat->step(2);
      Disc d = lat->disc(1);
      d.radius += 1e-3;
      lat->update_disc(1, d);
      lat->step(2);
    }
    ASSERT_TRUE(discs.stepped_compact());
    expect_same_fluid(discs, rows);
    // A new radius covers nodes, which the next call settles by dense steps; the one after is
    // compact again.
    for (Lattice<double>* lat : {&discs, &rows}) {
      lat->step(2);
      Disc d = lat->disc(1);
      d.radius *= 1.3;
      lat->update_disc(1, d);
      lat->step(1);
    }
    expect_same_fluid(discs, rows);
    for (Lattice<double>* lat : {&discs, &rows}) lat->step(3);
    ASSERT_TRUE(discs.stepped_compact());
    expect_same_fluid(discs, rows);
    // A disc moved away and back before the next call: the nodes it covered and released on the
    // way are settled as the dense rows settle them.
    for (Lattice<double>* lat : {&discs, &rows}) {
      lat->step(2);
      Disc d = lat->disc(0);
      const double x = d.x;
      d.x = x + 1.3;
      lat->update_disc(0, d);
      d.x = x;
      lat->update_disc(0, d);
      lat->step(3);
    }
    expect_same_fluid(discs, rows);
    for (Lattice<double>* lat : {&discs, &rows}) lat->step(2);
    ASSERT_TRUE(discs.stepped_compact());
    expect_same_fluid(discs, rows);
    // A moved disc covers and uncovers nodes at once (the mass is over the new fluid nodes), and
    // has its links built again at the next step, by the dense rows.
    for (Lattice<double>* lat : {&discs, &rows}) {
      Disc d = lat->disc(0);
      d.x += 1.0;
      lat->update_disc(0, d);
    }
    ASSERT_EQ(discs.total_mass(), rows.total_mass());
    discs.step(1);
    rows.step(1);
    EXPECT_FALSE(discs.stepped_compact());
    expect_same_fluid(discs, rows);
  }
}

TEST(CompactSteps, AnUnstableStepIsReportedAsTheDenseRowsReportIt) {
  // The health check finds the first bad node in the dense array, which the compact steps bring
  // up to date for it: the message names the node and its density and velocity a step on.
  for (IndexedAccess access : both_accesses) {
    SCOPED_TRACE(name(access));
    auto message = [access](bool compact) {
      Lattice<double> lat = porous<double>(compact, false, access);
      lat.step(3);
      int i = 0;
      while (lat.kind(i, 40) != NodeKind::Fluid) ++i;
      lat.set_node_equilibrium(i, 40, 1.0, 0.3, 0.0); // Mach 0.52, past the limit of 0.3
      try {
        lat.step(10);
      } catch (const hf::RunError& e) {
        EXPECT_EQ(lat.stepped_compact(), compact);
        return std::string(e.what());
      }
      return std::string("no error");
    };
    const std::string compact = message(true);
    EXPECT_NE(compact.find("Mach number past the limit at node"), std::string::npos) << compact;
    EXPECT_EQ(compact, message(false));
  }
}

TEST(CompactSteps, TheTwoAccessesTakeTwoWaysWhereTheBuildCanGather) {
  // Otherwise the tests above would run one way twice.
  EXPECT_FALSE(uses_gathers(IndexedAccess::Scalar));
#if defined(__AVX512F__)
  EXPECT_TRUE(uses_gathers(IndexedAccess::Gathers));
#else
  EXPECT_FALSE(uses_gathers(IndexedAccess::Gathers));
#endif
}

TEST(CompactSteps, AStepThatStopsACallLeavesTheFluidOfTheDenseRows) {
  // Compact steps run a step's disc links in the step before, right after the block of their
  // later node; the step that stops the call takes them back, so the fluid is the dense rows'
  // after the same steps, bit for bit, with the same error, and the forces to round-off. On one
  // thread and on two, where the links across the two parts run before the sweep instead; the fluid
  // too fast at the first step, a NaN there (which the links run for the next step read, but the
  // forces must not keep), or the flow past a low Mach limit some steps in.
  enum class Bad { Fast, NaN, Later };
  for (const auto [nx, ny, threads] : {std::array<int, 3>{96, 80, 1}, {384, 256, 2}})
    for (const Bad bad : {Bad::Fast, Bad::NaN, Bad::Later})
      for (IndexedAccess access : both_accesses) {
        SCOPED_TRACE(std::to_string(threads) + " threads, case " + std::to_string(int(bad)) + ", " +
                     name(access));
        auto stopped = [&](bool compact) {
          // The body force of 1e-5 takes the flow past Mach 1e-4 in a few steps.
          Lattice<double> lat = packing<double>(compact, false, nx, ny, threads,
                                                bad == Bad::Later ? 1e-4 : 0.3, access);
          lat.step(3);
          // A node whose neighbours two nodes out are fluid: no link of the first step reads it.
          auto open = [&](int i) {
            for (int dj = -2; dj <= 2; ++dj)
              for (int di = -2; di <= 2; ++di)
                if (lat.kind(i + di, 40 + dj) != NodeKind::Fluid) return false;
            return true;
          };
          int i = 2;
          while (!open(i)) ++i;
          if (bad == Bad::Fast) lat.set_node_equilibrium(i, 40, 1.0, 0.45, 0.0); // Mach 0.78
          if (bad == Bad::NaN)
            lat.set_node_equilibrium(i, 40, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
          std::string error = "no error";
          try {
            lat.step(50);
          } catch (const hf::RunError& e) {
            error = e.what();
          }
          EXPECT_EQ(lat.stepped_compact(), compact);
          return std::pair{std::move(lat), error};
        };
        auto [compact, compact_error] = stopped(true);
        auto [rows, rows_error] = stopped(false);
        EXPECT_NE(compact_error.find(bad == Bad::Later ? "lbm: unstable at step"
                                                       : "lbm: unstable at step 4:"),
                  std::string::npos)
            << compact_error;
        EXPECT_EQ(bad == Bad::Later, compact_error.find("at step 4:") == std::string::npos)
            << "the later case must stop some steps in";
        EXPECT_EQ(compact_error, rows_error);
        if (bad != Bad::NaN) expect_same_fluid(compact, rows);
        EXPECT_EQ(compact.force_steps(), rows.force_steps());
        // The sums lose what the stopped step added to them to round-off; a NaN it met is not kept.
        double scale = 0.0;
        for (int k = 0; k < rows.disc_count(); ++k) {
          ASSERT_TRUE(std::isfinite(rows.force(k)[0]) && std::isfinite(rows.force(k)[1])) << k;
          scale = std::max({scale, std::abs(rows.force(k)[0]), std::abs(rows.force(k)[1])});
        }
        ASSERT_GT(scale, 0.0);
        for (int k = 0; k < rows.disc_count(); ++k) {
          EXPECT_NEAR(compact.force(k)[0], rows.force(k)[0], 1e-12 * scale) << k;
          EXPECT_NEAR(compact.force(k)[1], rows.force(k)[1], 1e-12 * scale) << k;
          EXPECT_NEAR(compact.torque(k), rows.torque(k), 1e-12 * scale * nx) << k;
        }
      }
}

TEST(CompactSteps, ADiscThatMovesGoesBackToDenseRows) {
  // A disc with a velocity has a wall term and changes nodes: the geometry is not fixed.
  Lattice<double> lat = packing<double>(true, false);
  lat.step(2);
  ASSERT_TRUE(lat.stepped_compact());
  Disc d = lat.disc(0);
  d.vx = 0.01;
  lat.update_disc(0, d);
  lat.step(2);
  EXPECT_FALSE(lat.stepped_compact());
}

} // namespace
