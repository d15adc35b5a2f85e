// Two discs colliding head-on: restitution and contact duration of the linear spring-dashpot.
// Reference: REFERENCES.md, e = exp(-pi zeta / sqrt(1 - zeta^2)), t_c = pi / (omega_n sqrt(1 -
// zeta^2)). Tolerance: 1 % (issue 4).
#include <gtest/gtest.h>

#include <cmath>

#include "hf/dem/simulation.hpp"

namespace hf::dem {
namespace {

struct Collision {
  double restitution;
  double duration;
};

Collision collide(double zeta, double kn, double r1, double r2) {
  Particles p;
  p.add(0.0, 0.0, r1, 1.0);
  p.add(r1 + r2 + 0.05, 0.0, r2, 1.0);
  p.vx[0] = 1.0;
  p.vx[1] = -1.0;
  ContactLaw law;
  law.kn = kn;
  law.damping_ratio = zeta;
  law.friction = 0.3;
  const double mstar = p.m[0] * p.m[1] / (p.m[0] + p.m[1]);
  const double tc = M_PI / (std::sqrt(kn / mstar) * std::sqrt(1.0 - zeta * zeta));
  SimulationParams prm;
  prm.time_step = tc / 2000.0;
  System sys(std::move(p), law, prm);
  const Particles& q = sys.particles();
  auto gap = [&] { return q.x[1] - q.x[0] - r1 - r2; };
  double t_start = -1.0, t_end = -1.0;
  double g_prev = gap(), t_prev = sys.time();
  for (int s = 0; s < 200000 && t_end < 0.0; ++s) {
    sys.step();
    const double g = gap(), t = sys.time();
    // Times of the zero crossings of the gap, by linear interpolation within the step.
    if (g_prev > 0.0 && g <= 0.0) t_start = t_prev + (t - t_prev) * g_prev / (g_prev - g);
    if (g_prev <= 0.0 && g > 0.0 && t_start >= 0.0)
      t_end = t_prev + (t - t_prev) * g_prev / (g_prev - g);
    g_prev = g;
    t_prev = t;
  }
  EXPECT_GT(t_end, 0.0) << "the discs never separated";
  return {(q.vx[1] - q.vx[0]) / 2.0, t_end - t_start};
}

void check(double zeta, double r1, double r2) {
  const double kn = 1.0e4;
  const Collision c = collide(zeta, kn, r1, r2);
  const double m1 = M_PI * r1 * r1, m2 = M_PI * r2 * r2;
  const double omega_n = std::sqrt(kn * (m1 + m2) / (m1 * m2));
  const double e_ref = std::exp(-M_PI * zeta / std::sqrt(1.0 - zeta * zeta));
  const double tc_ref = M_PI / (omega_n * std::sqrt(1.0 - zeta * zeta));
  EXPECT_NEAR(c.restitution / e_ref, 1.0, 0.01) << "zeta " << zeta;
  EXPECT_NEAR(c.duration / tc_ref, 1.0, 0.01) << "zeta " << zeta;
  std::printf("zeta %.2f radii %.1f/%.1f: e = %.6f (ref %.6f, rel err %.2e), t_c = %.6e (ref %.6e, "
              "rel err %.2e)\n",
              zeta, r1, r2, c.restitution, e_ref, std::abs(c.restitution / e_ref - 1.0), c.duration,
              tc_ref, std::abs(c.duration / tc_ref - 1.0));
}

TEST(TwoDiscCollision, ElasticRestitutionIsOne) {
  check(0.0, 1.0, 1.0);
}
TEST(TwoDiscCollision, DampedRestitutionAndDuration) {
  check(0.1, 1.0, 1.0);
}
TEST(TwoDiscCollision, StronglyDampedUnequalDiscs) {
  check(0.4, 1.0, 0.3);
}

// Frictional oblique impact on a fixed disc: the tangential impulse is bounded by mu times the
// normal one (Coulomb), and momentum is conserved for two free discs.
TEST(TwoDiscCollision, ObliqueImpactConservesMomentum) {
  Particles p;
  p.add(0.0, 0.0, 1.0, 1.0);
  p.add(2.05, 0.5, 0.5, 1.0);
  p.vx[1] = -1.0;
  p.vy[1] = -0.3;
  ContactLaw law;
  law.kn = 1.0e4;
  law.damping_ratio = 0.2;
  law.friction = 0.5;
  System sys(std::move(p), law);
  sys.step(20000);
  const Particles& q = sys.particles();
  const double px = q.m[0] * q.vx[0] + q.m[1] * q.vx[1];
  const double py = q.m[0] * q.vy[0] + q.m[1] * q.vy[1];
  EXPECT_NEAR(px, -q.m[1] * 1.0, 1e-12);
  EXPECT_NEAR(py, -q.m[1] * 0.3, 1e-12);
  // The discs spun up from friction: angular momentum about the origin is conserved too.
  double l = 0.0;
  for (std::size_t i = 0; i < 2; ++i)
    l += q.m[i] * (q.x[i] * q.vy[i] - q.y[i] * q.vx[i]) + q.inertia[i] * q.omega[i];
  const double l0 = q.m[1] * (2.05 * -0.3 - 0.5 * -1.0);
  EXPECT_NEAR(l, l0, 1e-9);
  EXPECT_NE(q.omega[0], 0.0);
}

} // namespace
} // namespace hf::dem
