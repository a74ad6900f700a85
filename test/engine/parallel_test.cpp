// core/parallel.h: how many threads a loop is given.
#include <gtest/gtest.h>

#include "soil_dem/core/parallel.h"

namespace soil_dem {
namespace {

TEST(Parallel, ALoopGetsAThreadPerFullShareOfWork) {
  EXPECT_EQ(team_for(1'000'000, 4096, 1), 1);
  EXPECT_EQ(team_for(4'000, 4096, 2), 1);   // less than a share for each of two threads
  EXPECT_EQ(team_for(8'191, 4096, 2), 1);
  EXPECT_EQ(team_for(8'192, 4096, 2), 2);
  EXPECT_EQ(team_for(12'288, 4096, 4), 3);  // three shares: three of the four threads
  EXPECT_EQ(team_for(1'000'000, 4096, 4), 4);
  EXPECT_EQ(team_for(0, 4096, 4), 1);
}

TEST(Parallel, AGrainOfZeroGivesEveryLoopAllThreads) {
  EXPECT_EQ(team_for(1, 0.0 * kTeamPairEntries, 2), 2);
  EXPECT_EQ(team_for(0, 0.0, 3), 3);
  EXPECT_EQ(team_for(10, 0.0, 1), 1);
}

}  // namespace
}  // namespace soil_dem
