// Injection by the seed's Eq. 7 into a closed box: the injected mass follows the requested ramp.
#include "hf/lbm/lattice.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

using namespace hf::lbm;

Lattice<double> closed_box() {
  LatticeParams p;
  p.nx = 64;
  p.ny = 64;
  p.tau = 0.8;
  Lattice<double> lat(p);
  for (Side s : {Side::Left, Side::Right, Side::Bottom, Side::Top})
    lat.set_boundary(s, {BoundaryKind::Wall});
  return lat;
}

TEST(Injection, PressureRampInClosedBox) {
  Lattice<double> lat = closed_box();
  const double p0 = lat.region_pressure();
  const double rate = 5e-7; // pressure per step; 20000 steps >> the acoustic time 64 sqrt(3)
  lat.set_injection({InjectionMode::PressureRamp, 32.0, 32.0, 4.0, rate, 1.0});
  const double m0 = lat.total_mass();
  const int steps = 20000;
  lat.step(steps);
  // Quasi-static: the whole box follows the ramp, so the mass added is Delta p / c_s^2 per node.
  const double expected = rate * steps / d2q9::cs2 * double(lat.fluid_nodes());
  std::printf("ramp: injected %.6f, expected %.6f (%.3f %%), region p - p0 = %.6e (ramp %.6e)\n",
              lat.injected_mass(), expected, 100.0 * (lat.injected_mass() / expected - 1.0),
              lat.region_pressure() - p0, rate * steps);
  EXPECT_NEAR(lat.injected_mass(), expected, 0.01 * expected) << "injected mass within 1 % of ramp";
  // Quasi-static: far from the region, in a corner, the pressure is on the ramp too (the region's
  // own is the ramp by construction of the source, so it tells nothing; measured 0.44 % below).
  const double corner = d2q9::cs2 * (lat.density(1, 1) - 1.0);
  std::printf("ramp: corner p - p0 = %.6e\n", corner);
  EXPECT_NEAR(corner, rate * steps, 0.02 * rate * steps) << "the far corner on the ramp within 2 %";
  EXPECT_NEAR(lat.total_mass() - m0, lat.injected_mass(), 1e-9 * m0)
      << "closed box: the mass gained is the mass injected";
}

TEST(Injection, CeilingStopsTheRamp) {
  Lattice<double> lat = closed_box();
  const double p0 = lat.region_pressure();
  const double rise = 2e-3;
  lat.set_injection({InjectionMode::PressureRamp, 32.0, 32.0, 4.0, 2e-6, p0 + rise});
  lat.step(3000); // the ceiling is reached after 1000 steps
  const double mass = lat.injected_mass();
  lat.step(2000);
  std::printf("ceiling: region p - p0 = %.6e (ceiling %.1e), mass added after it %.3e of %.3e\n",
              lat.region_pressure() - p0, rise, lat.injected_mass() - mass, mass);
  EXPECT_NEAR(lat.region_pressure() - p0, rise, 0.01 * rise) << "region pressure at the ceiling";
  EXPECT_LT(lat.injected_mass() - mass, 0.01 * mass) << "no more mass once the box is at ceiling";
}

TEST(Injection, MassRate) {
  Lattice<double> lat = closed_box();
  const double m0 = lat.total_mass();
  lat.set_injection({InjectionMode::MassRate, 20.0, 40.0, 3.0, 0.01, 0.0});
  lat.step(1000);
  EXPECT_NEAR(lat.injected_mass(), 10.0, 1e-9) << "mass rate 0.01 per step for 1000 steps";
  EXPECT_NEAR(lat.total_mass() - m0, 10.0, 1e-8) << "closed box keeps the injected mass";
}

} // namespace
