// Restart: a run stopped, checkpointed and restarted gives bitwise the same state, events and
// energy as the uninterrupted run (exact comparison).
#include <gtest/gtest.h>

#include <cmath>

#include "hf/dem/packing.hpp"
#include "hf/dem/simulation.hpp"

namespace hf::dem {
namespace {

System make_rock() {
  const PackingParams pp = borehole_rock_params(12.0, 1.5, 4);
  const Packing pk = generate_packing(pp);
  ContactLaw law;
  law.modulus = 1.0e4;
  law.damping_ratio = 0.1;
  law.friction = 0.5;
  SimulationParams prm;
  prm.local_damping = 0.1;
  prm.energy_every = 50;
  System sys(Particles::from_discs(pk.x, pk.y, pk.r, 2.6), law, prm);
  BondParams bp;
  bp.modulus = 1.0e4;
  bp.tensile_strength = 2.0;
  bp.shear_strength = 6.0;
  sys.bond_close_pairs(bp, 1e-3);
  Wall top;
  top.px = 0.0;
  top.py = 12.0;
  top.ny = -1.0;
  top.mode = WallMode::Servo;
  top.target_stress = 5.0;
  top.length = 12.0;
  top.max_speed = 0.2;
  top.friction = 0.3;
  Wall bottom;
  sys.add_wall(bottom);
  sys.add_wall(top);
  for (std::size_t i = 0; i < sys.particles().size(); ++i) {
    const double dx = sys.particles().x[i] - 6.0, dy = sys.particles().y[i] - 6.0;
    const double d = std::hypot(dx, dy);
    if (d < 1.5 + 2.0 * sys.particles().r[i]) {
      sys.particles().fx_fluid[i] = 8.0 * sys.particles().r[i] * dx / d;
      sys.particles().fy_fluid[i] = 8.0 * sys.particles().r[i] * dy / d;
    }
  }
  return sys;
}

TEST(Checkpoint, RestartContinuesBitwise) {
  System whole = make_rock();
  whole.step(3000);

  System first = make_rock();
  first.step(1500);
  System second(first.state());
  second.step(1500);

  ASSERT_GT(whole.broken_bonds(), 0) << "the case should break bonds";
  std::printf("after 3000 steps: %lld broken bonds, t = %.6f\n",
              static_cast<long long>(whole.broken_bonds()), whole.time());
  EXPECT_EQ(second.step_count(), whole.step_count());
  EXPECT_EQ(second.time(), whole.time());
  EXPECT_EQ(second.particles().x, whole.particles().x);
  EXPECT_EQ(second.particles().vy, whole.particles().vy);
  EXPECT_EQ(second.particles().omega, whole.particles().omega);
  EXPECT_EQ(second.broken_bonds(), whole.broken_bonds());
  EXPECT_EQ(second.walls()[1].py, whole.walls()[1].py);
  EXPECT_EQ(second.energy().dissipated, whole.energy().dissipated);
  EXPECT_EQ(second.energy_history().size(), whole.energy_history().size());
}

} // namespace
} // namespace hf::dem
