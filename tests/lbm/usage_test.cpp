// Bad parameters are refused with hf::UsageError naming the quantity; an unstable run stops with
// hf::RunError saying what, where and when; the unit converter derives tau, Mach and Reynolds.
#include "hf/errors.hpp"
#include "hf/lbm/lattice.hpp"
#include "hf/lbm/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace {

using namespace hf::lbm;

template <typename Error, typename Fn> std::string message_of(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error thrown)";
}

LatticeParams small() {
  LatticeParams p;
  p.nx = 16;
  p.ny = 16;
  return p;
}

TEST(Usage, TauAtOrBelowHalfRefused) {
  for (double tau : {0.5, 0.3, std::nan("")}) {
    LatticeParams p = small();
    p.tau = tau;
    const std::string m = message_of<hf::UsageError>([&] { Lattice<double> lat(p); });
    EXPECT_NE(m.find("tau"), std::string::npos) << m;
  }
}

TEST(Usage, BadSizesAndMagicRefused) {
  LatticeParams p = small();
  p.nx = 0;
  EXPECT_NE(message_of<hf::UsageError>([&] { Lattice<float> lat(p); }).find("nx"),
            std::string::npos);
  p = small();
  p.collision = Collision::Trt;
  p.magic = -1.0;
  EXPECT_NE(message_of<hf::UsageError>([&] { Lattice<float> lat(p); }).find("magic"),
            std::string::npos);
}

TEST(Usage, PoreWakeOutsideItsRangeRefused) {
  // The lumped pore follows small motions only: (0, 1/2] lattice spacings.
  for (double wake : {0.0, -1.0, 0.6, std::nan("")}) {
    LatticeParams p = small();
    p.pore_wake = wake;
    const std::string m = message_of<hf::UsageError>([&] { Lattice<double> lat(p); });
    EXPECT_NE(m.find("pore_wake"), std::string::npos) << m;
  }
}

TEST(Usage, DiscOutsideDomainRefused) {
  Lattice<double> lat(small());
  const std::string m = message_of<hf::UsageError>([&] {
    lat.add_disc(Disc{20.0, 8.0, 0, 0, 0, 2.0});
  });
  EXPECT_NE(m.find("disc 0"), std::string::npos) << m;
  EXPECT_NE(m.find("outside"), std::string::npos) << m;
  EXPECT_THROW(lat.add_disc(Disc{8.0, 8.0, 0, 0, 0, -1.0}), hf::UsageError);
}

// A coupled DEM moves its discs through update_disc every window: each bad value is refused
// with the disc and the reason, and the disc stays where it was.
TEST(Usage, BadDiscUpdateRefused) {
  Lattice<double> lat(small());
  lat.add_disc(Disc{8.0, 8.0, 0, 0, 0, 2.0});
  struct Case {
    Disc disc;
    int k;
    const char* reason;
  };
  const Case cases[] = {
      {Disc{8.0, 8.0, 0, 0, 0, 2.0}, 1, "no disc 1"},
      {Disc{8.0, 8.0, 0, 0, 0, -1.0}, 0, "disc 0: radius must be positive"},
      {Disc{8.0, 8.0, 0, 0, 0, std::nan("")}, 0, "disc 0: radius must be positive"},
      {Disc{20.0, 8.0, 0, 0, 0, 2.0}, 0, "disc 0: centre outside the domain"},
      {Disc{8.0, std::nan(""), 0, 0, 0, 2.0}, 0, "disc 0: centre outside the domain"},
      {Disc{8.0, 8.0, 0, 0, 0, 2.0, true}, 0, "disc 0: cannot change between disc and inverse"},
  };
  for (const Case& c : cases) {
    const std::string m = message_of<hf::UsageError>([&] { lat.update_disc(c.k, c.disc); });
    EXPECT_NE(m.find(c.reason), std::string::npos) << m;
  }
  EXPECT_EQ(lat.disc(0).x, 8.0);
  EXPECT_EQ(lat.disc(0).radius, 2.0);
  lat.update_disc(0, Disc{8.5, 8.0, 0.01, 0, 0, 2.0});
  EXPECT_EQ(lat.disc(0).x, 8.5);
}

TEST(Usage, BoundaryFasterThanMachLimitRefused) {
  Lattice<double> lat(small());
  const std::string m = message_of<hf::UsageError>([&] {
    lat.set_boundary(Side::Top, {BoundaryKind::Wall, {0.5, 0.0}});
  });
  EXPECT_NE(m.find("top"), std::string::npos) << m;
  EXPECT_NE(m.find("Mach"), std::string::npos) << m;
}

TEST(Usage, PeriodicSidesStayPaired) {
  Lattice<double> lat(small());
  lat.set_boundary(Side::Left, {BoundaryKind::Wall});
  EXPECT_EQ(lat.boundary(Side::Right).kind, BoundaryKind::Wall);
  lat.set_boundary(Side::Right, {BoundaryKind::Periodic});
  EXPECT_EQ(lat.boundary(Side::Left).kind, BoundaryKind::Periodic);
}

TEST(Health, NanStopsTheRunWithWhereAndWhen) {
  Lattice<double> lat(small());
  lat.step(3);
  lat.set_node_equilibrium(5, 7, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  const std::string m = message_of<hf::RunError>([&] { lat.step(10); });
  EXPECT_NE(m.find("NaN"), std::string::npos) << m;
  EXPECT_NE(m.find("step 4"), std::string::npos) << m;
  EXPECT_NE(m.find("node ("), std::string::npos) << m;
}

// Every way a density goes bad is caught by the bulk pass at the step it appears, in both AA
// phases (the even and odd steps run different kernels) and both precisions: the pass tests the
// density alone (bad_node, collision.hpp), so this is what fails if that test misses a class of
// values. The whole lattice goes bad at once, so no neighbour's Mach number is found first and
// a missed class is never caught (the fluid stays at rest). The message describes the state after
// the step: a zero or infinite density has made the velocity NaN by then.
template <typename T> void expect_every_bad_density_caught() {
  struct Bad {
    double rho;
    const char* what;
  };
  const Bad bads[] = {{-10.0, "density is not positive"},
                      {0.0, "density is NaN"},
                      {double(std::numeric_limits<T>::min()) / 2, "density underflowed"},
                      {std::numeric_limits<double>::infinity(), "density is NaN"},
                      {std::numeric_limits<double>::quiet_NaN(), "density is NaN"}};
  for (const Bad& bad : bads)
    for (int before : {3, 4}) {
      LatticeParams p = small();
      p.nx = 40; // rows of several vectors
      Lattice<T> lat(p);
      lat.step(before);
      lat.set_equilibrium(bad.rho, 0.0, 0.0);
      const std::string m = message_of<hf::RunError>([&] { lat.step(10); });
      const std::string at =
          "step " + std::to_string(before + 1) + ": " + bad.what + " at node (0, 0)";
      EXPECT_NE(m.find(at), std::string::npos) << "rho = " << bad.rho << ": " << m;
    }
}

TEST(Health, EveryBadDensityStopsTheRunInDouble) {
  expect_every_bad_density_caught<double>();
}

TEST(Health, EveryBadDensityStopsTheRunInFloat) {
  expect_every_bad_density_caught<float>();
}

TEST(Health, MachPastLimitStopsTheRun) {
  LatticeParams p = small();
  p.max_mach = 0.2;
  Lattice<double> lat(p);
  lat.set_equilibrium(1.0, 0.15, 0.0); // Mach 0.26
  const std::string m = message_of<hf::RunError>([&] { lat.step(1); });
  EXPECT_NE(m.find("Mach"), std::string::npos) << m;
  EXPECT_NE(m.find("step 1"), std::string::npos) << m;
}

TEST(Units, DerivedQuantities) {
  // Schafer-Turek 2D-1 at D = 20 nodes: dx = 0.005, nu = 1e-3, U_mean = 0.2, tau = 0.6.
  ModelUnits u;
  u.dx = 0.005;
  u.tau = 0.6;
  u.nu = 1e-3;
  u.velocity = 0.2;
  u.length = 0.1;
  const UnitConverter c(u);
  EXPECT_NEAR(c.dt(), 0.1 * 0.005 * 0.005 / 3e-3, 1e-15);
  EXPECT_NEAR(c.reynolds(), 20.0, 1e-12);
  EXPECT_NEAR(c.velocity_lattice(), 0.2 * c.dt() / 0.005, 1e-15);
  EXPECT_NEAR(c.mach(), c.velocity_lattice() * std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(c.nu_lattice(), 0.1 / 3.0, 1e-15);
  EXPECT_NEAR(c.velocity_to_model(c.velocity_to_lattice(0.3)), 0.3, 1e-15);
  ModelUnits v = u;
  v.tau = 0.0;
  v.dt = c.dt();
  EXPECT_NEAR(UnitConverter(v).tau(), 0.6, 1e-12);
  EXPECT_NE(c.summary().find("Mach"), std::string::npos);
}

TEST(Units, InsaneCasesRefused) {
  ModelUnits u;
  u.dx = 0.005;
  u.nu = 1e-3;
  u.velocity = 0.2;
  u.length = 0.1;
  u.tau = 0.505;
  EXPECT_NE(message_of<hf::UsageError>([&] { UnitConverter c(u); }).find("tau"), std::string::npos);
  u.tau = 0.0;
  u.dt = 0.01; // lattice velocity 0.4
  EXPECT_NE(message_of<hf::UsageError>([&] { UnitConverter c(u); }).find("Mach"),
            std::string::npos);
  u.tau = 0.6;
  EXPECT_NE(message_of<hf::UsageError>([&] { UnitConverter c(u); }).find("exactly one"),
            std::string::npos);
}

} // namespace
