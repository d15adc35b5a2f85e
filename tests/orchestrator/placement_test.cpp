// plan_placement: which cores the processes of a coupled run get, and when nothing is pinned.
#include "placement.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

using hf::orch::CoreClaim;
using hf::orch::least_busy_first;
using hf::orch::Placement;
using hf::orch::plan_placement;

TEST(Placement, SerialSharesTheFirstCoreGivenAndGivesTheLbmEveryCore) {
  const Placement p = plan_placement({2, 5, 7}, true, true, false, "");
  EXPECT_EQ(p.messages, std::vector<int>({2}));
  EXPECT_EQ(p.lbm, std::vector<int>({2, 5, 7}));
  EXPECT_EQ(p.lbm_env, std::vector<std::string>({"OMP_PLACES={2},{5},{7}", "OMP_PROC_BIND=close"}));
  EXPECT_NE(p.note.find("first thread on core 2, the LBM's other threads on cores 5 and 7"),
            std::string::npos)
      << p.note;
}

TEST(Placement, NothingIsPinnedAndTheNoteSaysWhy) {
  const struct {
    std::vector<int> cores;
    bool wanted, serial;
    const char* binding;
    const char* why;
  } cases[] = {{{0, 1}, false, true, "", "[coupling] pin = false"},
               {{0, 1}, true, false, "", "the parallel scheme computes both solvers at once"},
               {{3}, true, true, "", "one core"},
               {{0, 1}, true, true, "GOMP_CPU_AFFINITY", "GOMP_CPU_AFFINITY is set"}};
  for (const auto& c : cases) {
    const Placement p = plan_placement(c.cores, c.wanted, c.serial, false, c.binding);
    EXPECT_TRUE(p.messages.empty() && p.lbm.empty() && p.lbm_env.empty()) << c.why;
    EXPECT_EQ(p.note, std::string("orchestrator: processes not pinned (") + c.why + ")");
  }
}

TEST(Placement, SolversStartedElsewhereAreNotPlaced) {
  const Placement p = plan_placement({0, 1}, true, true, true, "");
  EXPECT_TRUE(p.messages.empty() && p.lbm.empty() && p.lbm_env.empty() && p.note.empty());
}

TEST(Placement, LeastBusyFirstReordersTheCoresGiven) {
  const std::vector<int> cores = hf::orch::allowed_cpus();
  ASSERT_FALSE(cores.empty());
  std::vector<int> ranked = least_busy_first(cores, 0.02);
  std::sort(ranked.begin(), ranked.end());
  EXPECT_EQ(ranked, cores); // the same cores (which first depends on the machine's load)
  EXPECT_EQ(least_busy_first({}, 0.0), std::vector<int>{});
}

TEST(Placement, ARunPinsOnlyWhereNoOtherRunHas) {
  char dir[] = "/tmp/hf_core_claims_XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  {
    CoreClaim first, second, third, elsewhere;
    EXPECT_TRUE(first.take({4, 9}, dir));
    EXPECT_FALSE(second.take({4, 9}, dir)); // 4 is the first run's
    EXPECT_TRUE(third.take({9, 5}, dir));   // only the messages' core stays taken
    EXPECT_FALSE(elsewhere.take({5, 9}, dir));
    EXPECT_TRUE(elsewhere.take({5, 7}, dir));
  }
  CoreClaim later; // the claims above ended with their objects
  EXPECT_TRUE(later.take({4, 9}, dir));
  std::filesystem::remove_all(dir);
}
