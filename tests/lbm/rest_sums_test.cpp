// Discs at rest: the link passes add f_in + f_out up per link over the steps of a call and turn
// the sums into force, torque and drag at its end, or before the links change within it. That
// must give what one sum a step gives: a call of n steps against n calls of one step (each call's
// sums flushed at once), equal to round-off (tolerance 1e-12 of the largest force on any disc;
// the two add the same terms in another order).
#include "hf/errors.hpp"
#include "hf/lbm/lattice.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace {

using namespace hf::lbm;

// A periodic TRT lattice driven by a body force, with discs at rest; `compact` lets it take compact
// steps (the rest sums of compact_steps.cpp) where the scene allows them.
Lattice<double> driven(bool compact) {
  LatticeParams p;
  p.nx = 96;
  p.ny = 64;
  p.tau = 0.8;
  p.collision = Collision::Trt;
  p.body_force = {2e-5, 5e-6};
  p.compact_steps = compact;
  return Lattice<double>(p);
}

// Force, torque and drag of every disc agree between `one` and `many` to 1e-12 of the largest
// force; the disc `resting` must have felt a force.
void expect_same_forces(const Lattice<double>& one, const Lattice<double>& many, int resting) {
  double scale = 0.0;
  for (int k = 0; k < many.disc_count(); ++k)
    scale = std::max({scale, std::abs(many.force(k)[0]), std::abs(many.force(k)[1])});
  ASSERT_GT(std::abs(many.force(resting)[0]), 1e-8) << "the flow must push the disc at rest";
  const double tol = 1e-12 * scale;
  for (int k = 0; k < many.disc_count(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(one.force(k)[0], many.force(k)[0], tol);
    EXPECT_NEAR(one.force(k)[1], many.force(k)[1], tol);
    EXPECT_NEAR(one.torque(k), many.torque(k), tol * many.disc(k).radius);
    EXPECT_NEAR(one.drag(k)[0], many.drag(k)[0], 1e-12 * many.drag(k)[0]);
    EXPECT_NEAR(one.drag(k)[1], many.drag(k)[1], 1e-12 * many.drag(k)[1]);
    EXPECT_EQ(one.felt_fluid(k), many.felt_fluid(k));
  }
}

// One call of `n` steps on `one`, n calls of one step on `many`, forces averaged over all of them.
void step_both(Lattice<double>& one, Lattice<double>& many, int n) {
  one.reset_forces();
  many.reset_forces();
  one.step(n);
  for (int s = 0; s < n; ++s) many.step(1);
  ASSERT_EQ(one.force_steps(), n);
  ASSERT_EQ(many.force_steps(), n);
}

TEST(RestSums, ACallGivesTheForcesOfOneSumAStep) {
  for (bool compact : {false, true}) {
    SCOPED_TRACE(compact ? "compact steps" : "dense rows");
    Lattice<double> one = driven(compact), many = driven(compact);
    // Discs on a staggered grid with gaps of about two nodes: 43 % fluid, few enough for compact
    // steps.
    for (Lattice<double>* lat : {&one, &many})
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 6; ++i)
          lat->add_disc(Disc{8.3 + 16.0 * i + 0.7 * (j % 2), 8.1 + 16.0 * j + 0.4 * (i % 3), 0.0,
                             0.0, 0.0, 6.6 + 0.1 * ((i + j) % 3)});
    one.step(20);
    many.step(20);
    step_both(one, many, 9);
    ASSERT_EQ(one.stepped_compact(), compact);
    ASSERT_EQ(many.stepped_compact(), compact);
    expect_same_forces(one, many, 0);
  }
}

TEST(RestSums, LinksRebuiltWithinACallKeepTheSumsBeforeThem) {
  // A disc slides past one at rest two nodes from its surface: the nodes it covers and uncovers
  // rebuild the links within the call, and the sums must be taken first. The slider comes first,
  // so that its changing count of links moves where the resting disc's sums are kept.
  Lattice<double> one = driven(false), many = driven(false);
  for (Lattice<double>* lat : {&one, &many}) {
    Disc slider{40.4 + 8.0 + 2.0 + 5.0, 24.0, 0.0, 0.02, 0.0, 5.0};
    slider.motion = Motion::Moving;
    lat->add_disc(slider);
    lat->add_disc(Disc{40.4, 32.2, 0.0, 0.0, 0.0, 8.0});
  }
  step_both(one, many, 400);
  EXPECT_GT(one.disc(0).y, 31.0); // the slider went past
  expect_same_forces(one, many, 1);
}

TEST(RestSums, ACallThatStopsKeepsTheForcesOfItsSteps) {
  // The body force speeds the flow up until it passes the Mach limit, a few steps into a call: the
  // forces of the steps counted are those of as many calls of one step, the last of which stops
  // the same way.
  for (bool compact : {false, true}) {
    SCOPED_TRACE(compact ? "compact steps" : "dense rows");
    LatticeParams p;
    p.nx = 64;
    p.ny = 32;
    p.tau = 0.8;
    p.body_force = {2e-3, 0.0};
    p.compact_steps = compact;
    p.max_mach = 0.02;
    Lattice<double> one(p), many(p);
    for (Lattice<double>* lat : {&one, &many})
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 2; ++j)
          lat->add_disc(Disc{8.2 + 16.0 * i, 8.1 + 16.0 * j, 0.0, 0.0, 0.0, 7.0});
    EXPECT_THROW(one.step(200), hf::RunError);
    const std::int64_t counted = one.force_steps();
    ASSERT_GT(counted, 2);
    ASSERT_LT(counted, 200);
    ASSERT_EQ(one.stepped_compact(), compact);
    for (std::int64_t s = 1; s < counted; ++s) many.step(1);
    EXPECT_THROW(many.step(1), hf::RunError);
    ASSERT_EQ(many.force_steps(), counted);
    expect_same_forces(one, many, 0);
  }
}

} // namespace
