// Fluid drag integrated implicitly: a lone disc under a constant force F and a drag D relaxes to
// the terminal velocity F / D as v(t) = F / D (1 - exp(-D t / m)) (first-order ODE), and stays
// stable and monotone where an explicit drag (D dt / m > 2) would oscillate and grow.
#include <gtest/gtest.h>

#include <cmath>

#include "hf/dem/simulation.hpp"

namespace hf::dem {
namespace {

System lone_disc(double force, double drag, double drag_rotation, double torque) {
  Particles p;
  p.add(0.0, 0.0, 0.5, 1.0);
  p.fx_fluid[0] = force;
  p.drag[0] = drag;
  p.tq_fluid[0] = torque;
  p.drag_rotation[0] = drag_rotation;
  ContactLaw law;
  law.kn = 1.0;
  return System(std::move(p), law);
}

// Tolerance 1e-3 relative: backward Euler on the drag is first order, so dt D / m = 1e-3.
TEST(FluidDrag, RelaxesToTerminalVelocityAsTheOdeSays) {
  const double m = M_PI * 0.25, force = 2.0, drag = 3.0;
  System sys = lone_disc(force, drag, 0.0, 0.0);
  const double dt = 1e-3 * m / drag;
  sys.set_time_step(dt);
  const std::int64_t n = 1000;
  sys.step(n);
  const double t = sys.time();
  const double expected = force / drag * (1.0 - std::exp(-drag * t / m));
  EXPECT_NEAR(sys.particles().vx[0] / expected, 1.0, 1e-3);
}

TEST(FluidDrag, StiffDragStaysStableAndMonotone) {
  const double m = M_PI * 0.25, force = 2.0, drag = 400.0;
  System sys = lone_disc(force, drag, 0.0, 0.0);
  const double dt = sys.critical_time_step() * 0.5;
  ASSERT_GT(drag * dt / m, 2.0) << "the case must be one an explicit drag cannot take";
  sys.set_time_step(dt);
  double previous = 0.0;
  for (int k = 0; k < 200; ++k) {
    sys.step(1);
    const double v = sys.particles().vx[0];
    EXPECT_GE(v, previous - 1e-15);
    EXPECT_LE(v, force / drag * (1 + 1e-12));
    previous = v;
  }
  EXPECT_NEAR(previous, force / drag, 1e-9);
}

TEST(FluidDrag, RotationalDragSetsTheTerminalSpin) {
  const double torque = 0.1, drag_rotation = 0.5;
  System sys = lone_disc(0.0, 0.0, drag_rotation, torque);
  sys.set_time_step(0.5 * sys.critical_time_step());
  sys.step(20000);
  EXPECT_NEAR(sys.particles().omega[0], torque / drag_rotation, 1e-9);
}

} // namespace
} // namespace hf::dem
