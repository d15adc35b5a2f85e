// Walls: static equilibrium against a fixed wall, frictionless and frictional oblique impacts,
// a wall at prescribed velocity, and a servo wall holding a confining stress.
#include <gtest/gtest.h>

#include <cmath>

#include "hf/dem/packing.hpp"
#include "hf/dem/simulation.hpp"
#include "hf/errors.hpp"

namespace hf::dem {
namespace {

Wall floor_wall() {
  Wall w;
  w.px = 0.0;
  w.py = 0.0;
  w.nx = 0.0;
  w.ny = 1.0;
  return w;
}

// Reference: static overlap delta = F / kn. Tolerance 1e-6 relative.
TEST(Walls, DiscRestsOnFixedWall) {
  Particles p;
  p.add(0.0, 1.0, 1.0, 1.0);
  p.fy_fluid[0] = -50.0;
  ContactLaw law;
  law.kn = 1.0e4;
  law.damping_ratio = 0.3;
  SimulationParams prm;
  prm.local_damping = 0.5;
  System sys(std::move(p), law, prm);
  sys.add_wall(floor_wall());
  sys.step(20000);
  const double overlap = 1.0 - sys.particles().y[0];
  EXPECT_NEAR(overlap / (50.0 / 1.0e4), 1.0, 1e-6);
  EXPECT_NEAR(sys.walls()[0].force_y / -50.0, 1.0, 1e-6);
}

// Frictionless: the tangential velocity is untouched and no spin is made (to round-off).
TEST(Walls, FrictionlessObliqueImpactKeepsTangentialVelocity) {
  Particles p;
  p.add(0.0, 1.05, 1.0, 1.0);
  p.vx[0] = 0.7;
  p.vy[0] = -1.0;
  ContactLaw law;
  law.kn = 1.0e4;
  law.friction = 0.8; // particle-particle; the wall's own coefficient is 0
  System sys(std::move(p), law);
  sys.add_wall(floor_wall());
  sys.step(5000);
  EXPECT_GT(sys.particles().vy[0], 0.0);
  EXPECT_DOUBLE_EQ(sys.particles().vx[0], 0.7);
  EXPECT_EQ(sys.particles().omega[0], 0.0);
}

// Frictional: Coulomb bounds the tangential impulse by mu times the normal impulse; a grazing
// impact slides all through contact so the bound is reached (tolerance 1 %).
TEST(Walls, FrictionalImpactObeysCoulomb) {
  Particles p;
  p.add(0.0, 1.05, 1.0, 1.0);
  p.vx[0] = 5.0;
  p.vy[0] = -1.0;
  const double m = p.m[0];
  ContactLaw law;
  law.kn = 1.0e4;
  System sys(std::move(p), law);
  Wall w = floor_wall();
  w.friction = 0.3;
  sys.add_wall(w);
  sys.step(5000);
  const Particles& q = sys.particles();
  const double jn = m * (q.vy[0] + 1.0), jt = m * (5.0 - q.vx[0]);
  std::printf("grazing impact: tangential / normal impulse %.5f (mu 0.3)\n", jt / jn);
  EXPECT_NEAR(jt / jn, 0.3, 0.003);
  EXPECT_LT(q.omega[0], 0.0); // rolls forward, clockwise
}

TEST(Walls, PrescribedVelocityWallMoves) {
  Particles p;
  p.add(0.0, 5.0, 1.0, 1.0);
  ContactLaw law;
  law.kn = 1.0e4;
  SimulationParams prm;
  prm.time_step = 1e-3;
  System sys(std::move(p), law, prm);
  Wall w = floor_wall();
  w.mode = WallMode::Velocity;
  w.vy = 0.5;
  sys.add_wall(w);
  sys.step(4000); // 2 of the 3 length units to the disc
  EXPECT_NEAR(sys.walls()[0].shift_y, 2.0, 1e-9);
  EXPECT_EQ(sys.particles().vy[0], 0.0);
  sys.step(6000);
  EXPECT_GT(sys.particles().vy[0], 0.0); // pushed
}

// Servo wall on a loose packing in a box: the measured stress settles on the target, and the
// opposite wall carries the same force (no body force). Tolerance 1 %.
TEST(Walls, ServoWallHoldsTargetStress) {
  PackingParams pp = borehole_rock_params(8.0, 0.0, 3);
  const Packing pk = generate_packing(pp);
  Particles p = Particles::from_discs(pk.x, pk.y, pk.r, 2.6);
  ContactLaw law;
  law.modulus = 1.0e4;
  law.damping_ratio = 0.2;
  law.friction = 0.5;
  SimulationParams prm;
  prm.local_damping = 0.7;
  System sys(std::move(p), law, prm);
  auto wall = [](double px, double py, double nx, double ny) {
    Wall w;
    w.px = px;
    w.py = py;
    w.nx = nx;
    w.ny = ny;
    return w;
  };
  Wall top = wall(0.0, 8.2, 0.0, -1.0); // starts off the packing
  top.mode = WallMode::Servo;
  top.target_stress = 20.0;
  top.length = 8.0;
  top.max_speed = 0.5;
  Wall bottom = wall(0.0, 0.0, 0.0, 1.0);
  bottom.length = 8.0;
  sys.add_wall(bottom);
  sys.add_wall(top);
  sys.add_wall(wall(0.0, 0.0, 1.0, 0.0));
  sys.add_wall(wall(8.0, 0.0, -1.0, 0.0));
  sys.step(30000);
  std::printf("servo: top %.4f, bottom %.4f (target 20), top moved %.4f\n",
              sys.walls()[1].normal_stress, sys.walls()[0].normal_stress, sys.walls()[1].shift_y);
  EXPECT_NEAR(sys.walls()[1].normal_stress / 20.0, 1.0, 0.01);
  EXPECT_NEAR(sys.walls()[0].normal_stress / 20.0, 1.0, 0.01);
  // Energy budget: the servo wall's work went into stored, kinetic and dissipated energy.
  // Tolerance 0.5 % of that work (dashpot and slip work are integrated per step).
  const EnergyBudget e = sys.energy();
  std::printf("servo: wall work %.5e, stored + kinetic %.5e, dissipated %.5e, imbalance %.2e\n",
              e.external_work, e.total(), e.dissipated, e.balance() / e.external_work);
  EXPECT_GT(e.external_work, 0.0);
  EXPECT_LT(std::abs(e.balance()) / e.external_work, 0.005);
}

TEST(Walls, BadWallIsRefused) {
  Particles p;
  p.add(0.0, 5.0, 1.0, 1.0);
  ContactLaw law;
  law.kn = 1.0e4;
  System sys(std::move(p), law);
  Wall w = floor_wall();
  w.ny = 2.0;
  EXPECT_THROW(sys.add_wall(w), UsageError);
  w = floor_wall();
  w.mode = WallMode::Servo;
  EXPECT_THROW(sys.add_wall(w), UsageError); // no length, no speed limit
}

} // namespace
} // namespace hf::dem
