// Energy conservation with no damping and no breakage (REFERENCES.md, Energy): the total
// (kinetic + rotational + bond + contact) of a bonded, randomly shaken packing must not drift.
// Drift = difference of the mean total over the first and the last tenth of 1e5 steps, relative
// to the total. Tolerance: 1e-6 (issue 4). Velocity Verlet keeps a shadow energy exactly, so the
// total only fluctuates, boundedly, by O(dt^2); the step is a fortieth of the critical one, where
// the fluctuation is about 3e-6 and the drift of the windowed means well below it.
#include <gtest/gtest.h>

#include <cmath>

#include "hf/dem/packing.hpp"
#include "hf/dem/simulation.hpp"

namespace hf::dem {
namespace {

struct Drift {
  double drift, spread;
};

Drift run(double friction, std::size_t keep_every, std::int64_t steps) {
  PackingParams pp = borehole_rock_params(10.0, 0.0, 7);
  const Packing pk = generate_packing(pp);
  Particles p = Particles::from_discs(pk.x, pk.y, pk.r, 2.6);
  // Deterministic pseudo-random shake, small enough for no bond to break anyway.
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] = 0.01 * std::sin(12.9898 * static_cast<double>(i));
    p.vy[i] = 0.01 * std::cos(78.233 * static_cast<double>(i));
    p.omega[i] = 0.02 * std::sin(37.719 * static_cast<double>(i));
  }
  ContactLaw law;
  law.modulus = 1.0e4;
  law.friction = friction;
  BondParams bp;
  bp.modulus = 1.0e4;
  bp.tensile_strength = bp.shear_strength = 1e30;
  SimulationParams prm;
  prm.energy_every = 100;
  System sys(std::move(p), law, prm);
  sys.bond_close_pairs(bp, 1e-3);
  // Bonds removed by hand (keep_every > 1) leave free pairs that collide and separate.
  std::vector<Bond> kept;
  for (std::size_t k = 0; k < sys.bonds().size(); k += keep_every) kept.push_back(sys.bonds()[k]);
  sys.set_bonds(kept);
  sys.set_time_step(sys.critical_time_step() / 40.0);
  sys.step(steps);
  EXPECT_EQ(sys.broken_bonds(), 0);
  const auto& h = sys.energy_history();
  const std::size_t tenth = h.size() / 10;
  double first = 0.0, last = 0.0, lo = h[0].energy.balance(), hi = lo;
  for (std::size_t k = 0; k < tenth; ++k) {
    first += h[k].energy.balance() / static_cast<double>(tenth);
    last += h[h.size() - 1 - k].energy.balance() / static_cast<double>(tenth);
  }
  for (const EnergySample& s : h) {
    lo = std::min(lo, s.energy.balance());
    hi = std::max(hi, s.energy.balance());
  }
  const double e0 = h[0].energy.total();
  std::printf("friction %.1f: %zu discs, %zu bonds, %zu touching pairs, dt %.3e: drift %.2e, "
              "spread %.2e (relative), dissipated %.2e\n",
              friction, sys.particles().size(), sys.bonds().size(), sys.touching_pairs(),
              sys.time_step(), std::abs(last - first) / e0, (hi - lo) / e0,
              sys.energy().dissipated / e0);
  return {std::abs(last - first) / e0, (hi - lo) / e0};
}

TEST(EnergyConservation, UndampedBondedPackingDoesNotDrift) {
  const Drift d = run(0.0, 1, 100000);
  EXPECT_LT(d.drift, 1e-6);
}

// With friction, sliding dissipates most of the energy; total + dissipated must still balance.
// Tolerance 1e-3 of the initial energy: the slip work is integrated by the trapezoid rule.
TEST(EnergyConservation, FrictionalBudgetBalances) {
  const Drift d = run(0.5, 2, 100000);
  EXPECT_LT(d.drift, 1e-3);
}

} // namespace
} // namespace hf::dem
