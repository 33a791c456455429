#include <gtest/gtest.h>

#include <cmath>

#include "core/progress.h"

namespace tempo {
namespace {

TEST(RemainingSeconds, ExtrapolatesThisRunsRate) {
  // 10 of 100 in 5 s: 90 left at 2 a second.
  EXPECT_DOUBLE_EQ(RemainingSeconds(5.0, 0, 10, 100), 45.0);
}

// A resumed run (a training from its checkpoint, a grid from its partial trials) found 1500 of 12,000
// done. 6 more in 6 s is one a second, so 10,494 s are left, not 6 s x 10,494 / 1506.
TEST(RemainingSeconds, OfAResumedRunCountsOnlyThisRunsWork) {
  EXPECT_DOUBLE_EQ(RemainingSeconds(6.0, 1500, 1506, 12000), 10494.0);
}

TEST(RemainingSeconds, IsUnknownUntilThisRunHasDoneSome) {
  EXPECT_TRUE(std::isnan(RemainingSeconds(3.0, 0, 0, 100)));
  EXPECT_TRUE(std::isnan(RemainingSeconds(3.0, 40, 40, 100)));
  EXPECT_EQ(FormatDuration(RemainingSeconds(3.0, 40, 40, 100)), "?");
}

TEST(FormatDuration, PrintsHoursMinutesOrSeconds) {
  EXPECT_EQ(FormatDuration(12.4), "12 s");
  EXPECT_EQ(FormatDuration(185.0), "3 min 05 s");
  EXPECT_EQ(FormatDuration(3720.0), "1 h 02 min");
}

}  // namespace
}  // namespace tempo
