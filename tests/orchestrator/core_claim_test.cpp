// CoreClaim: a run pins its messages only to cores no other run has pinned its own to.
#include "core_claim.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

using hf::orch::CoreClaim;

namespace {
const std::string held = "another run has pinned its own to these cores";
}

TEST(CoreClaim, ARunPinsOnlyWhereNoOtherRunHas) {
  char dir[] = "/tmp/hf_core_claims_XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  {
    CoreClaim first, second, third, elsewhere;
    EXPECT_EQ(first.take({4, 9}, dir), "");
    EXPECT_EQ(second.take({9, 4}, dir), held); // 4 is the first run's
    EXPECT_EQ(third.take({9, 5}, dir), "");    // only the messages' core stays claimed
    EXPECT_EQ(elsewhere.take({5, 9}, dir), held);
    EXPECT_EQ(elsewhere.take({5, 7}, dir), "");
    EXPECT_EQ(elsewhere.take({6}, dir), ""); // lets 5 go
    CoreClaim again;
    EXPECT_EQ(again.take({5}, dir), "");
  }
  CoreClaim later; // the claims above ended with their objects
  EXPECT_EQ(later.take({4, 9}, dir), "");
  std::filesystem::remove_all(dir);
}

TEST(CoreClaim, ALockThatCannotBeTakenSaysWhich) {
  CoreClaim claim;
  const std::string why = claim.take({3, 1}, "/nonexistent/folder");
  EXPECT_EQ(why,
            "cannot lock /nonexistent/folder/hydrofrac-core-1.lock: No such file or directory");
}
