// KinematicsFilter: a particle that felt the fluid always goes to the LBM; one that did not goes
// only once it has moved past the tolerance since it last went; a zero tolerance sends everyone.
#include "hf/cp/kinematics_filter.hpp"

#include <gtest/gtest.h>

namespace {

using hf::cp::KinematicsFilter;
namespace cp = hf::cp;

cp::Kinematics three_at(double x0, double x1, double x2) {
  cp::Kinematics k;
  k.index = {0, 1, 2};
  k.x = {x0, 0.0, x1, 0.0, x2, 0.0};
  k.v = {1.0, 0.0, 2.0, 0.0, 3.0, 0.0};
  k.omega = {0.1, 0.2, 0.3};
  return k;
}

cp::Forces felt_by(std::vector<std::uint32_t> index) {
  cp::Forces f;
  f.index = index;
  f.force.assign(2 * index.size(), 0.0);
  f.torque.assign(index.size(), 0.0);
  return f;
}

TEST(KinematicsFilter, EveryoneGoesUntilTheLbmHasAnswered) {
  KinematicsFilter filter;
  filter.reset(three_at(0, 1, 2), 0.1);
  EXPECT_EQ(filter.select(three_at(0, 1, 2)).size(), 3u);
}

TEST(KinematicsFilter, OnlyTheWettedAndTheMovedGo) {
  KinematicsFilter filter;
  filter.reset(three_at(0, 1, 2), 0.1);
  filter.felt(felt_by({1}));
  // Particle 0 moved 0.05 (under the tolerance), 1 is wetted, 2 moved 0.2.
  const cp::Kinematics& sent = filter.select(three_at(0.05, 1.0, 2.2));
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent.index[0], 1u);
  EXPECT_EQ(sent.index[1], 2u);
  EXPECT_EQ(sent.x[2], 2.2);
  EXPECT_EQ(sent.v[2], 3.0);
  EXPECT_EQ(sent.omega[1], 0.3);
  // Particle 0 creeps on: measured from where it last went (0), so it goes at 0.12, not before.
  EXPECT_EQ(filter.select(three_at(0.09, 1.0, 2.2)).size(), 1u);
  const cp::Kinematics& later = filter.select(three_at(0.12, 1.0, 2.2));
  ASSERT_EQ(later.size(), 2u);
  EXPECT_EQ(later.index[0], 0u);
}

TEST(KinematicsFilter, ZeroToleranceSendsEveryone) {
  KinematicsFilter filter;
  filter.reset(three_at(0, 1, 2), 0.0);
  filter.felt(felt_by({}));
  EXPECT_EQ(filter.select(three_at(0, 1, 2)).size(), 3u);
}

} // namespace
