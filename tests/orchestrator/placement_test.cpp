// plan_placement: which cores the processes of a coupled run get, and when nothing is pinned.
#include "placement.hpp"

#include <gtest/gtest.h>

using hf::orch::Placement;
using hf::orch::PlacementRequest;
using hf::orch::plan_placement;

namespace {
PlacementRequest request(std::vector<int> cores) {
  PlacementRequest r;
  r.cores = std::move(cores);
  return r;
}
} // namespace

TEST(Placement, SerialSharesTheFirstCoreGivenAndGivesTheLbmEveryCore) {
  const Placement p = plan_placement(request({7, 2, 5})); // 7 the least busy
  EXPECT_EQ(p.message_core, 7);
  EXPECT_EQ(p.lbm, std::vector<int>({7, 2, 5})); // the others in their order
  EXPECT_EQ(p.lbm_env, std::vector<std::string>({"OMP_WAIT_POLICY=passive",
                                                 "OMP_PLACES={7},{2},{5}", "OMP_PROC_BIND=close"}));
  EXPECT_EQ(p.dem_env, std::vector<std::string>({"OMP_WAIT_POLICY=passive"}));
  EXPECT_NE(p.note.find("first thread on core 7, the LBM's other threads on cores 2 and 5"),
            std::string::npos)
      << p.note;
  EXPECT_NE(plan_placement(request({1, 0})).note.find("other threads on core 0 ("),
            std::string::npos);
}

TEST(Placement, NothingIsPinnedAndTheNoteSaysWhy) {
  auto with = [](auto change) {
    PlacementRequest r = request({0, 1});
    change(r);
    return r;
  };
  const std::pair<PlacementRequest, std::string> cases[] = {
      {with([](auto& r) { r.wanted = false; }), "[coupling] pin = false"},
      {with([](auto& r) { r.serial = false; }),
       "the parallel scheme computes both solvers at once"},
      {request({3}), "one core"},
      {request({}), "the cores this process may use could not be read"},
      {with([](auto& r) { r.user_binding = "KMP_AFFINITY"; }), "KMP_AFFINITY is set"},
      {with([](auto& r) { r.claim_refused = "another run has pinned its own to these cores"; }),
       "another run has pinned its own to these cores"}};
  for (const auto& [r, why] : cases) {
    const Placement p = plan_placement(r);
    EXPECT_TRUE(p.message_core < 0 && p.lbm.empty()) << why;
    EXPECT_EQ(p.lbm_env, std::vector<std::string>({"OMP_WAIT_POLICY=passive"})) << why;
    EXPECT_EQ(p.dem_env, p.lbm_env) << why;
    EXPECT_EQ(p.note, "orchestrator: processes not pinned (" + why + ")");
  }
}

TEST(Placement, RunsThatLaunchNoSolversAreNotPlaced) { // --attach and --check
  PlacementRequest r = request({0, 1});
  r.launches = false;
  const Placement p = plan_placement(r);
  EXPECT_TRUE(p.message_core < 0 && p.lbm.empty() && p.note.empty());
}

TEST(Placement, AWaitPolicyOfTheUsersOwnRules) {
  PlacementRequest r = request({0, 1});
  r.user_wait_policy = true;
  const Placement pinned = plan_placement(r);
  EXPECT_TRUE(pinned.dem_env.empty());
  EXPECT_EQ(pinned.lbm_env.size(), 2u); // the places alone
  r.wanted = false;
  const Placement left = plan_placement(r);
  EXPECT_TRUE(left.dem_env.empty() && left.lbm_env.empty());
}
