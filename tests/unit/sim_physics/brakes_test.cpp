// The simulated arms' brakes: closed before the first command, released by a command,
// closed again after `timeout` silent ticks (not one tick earlier), released again.
#include <gtest/gtest.h>

#include "sa/sim/brakes.hpp"

namespace sa::sim {
namespace {

TEST(Brakes, HoldUntilTheFirstCommand) {
  Brakes b(5);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(b.update(false));
  EXPECT_FALSE(b.ever_commanded());
  EXPECT_EQ(b.engagements(), 0) << "holding before the first command is not a timeout";
  EXPECT_FALSE(b.update(true));
}

TEST(Brakes, CloseAfterExactlyTheTimeoutAndReleaseOnTheNextCommand) {
  Brakes b(5);
  ASSERT_FALSE(b.update(true));
  for (int i = 1; i < 5; ++i) {
    EXPECT_FALSE(b.update(false)) << "silent tick " << i;
    EXPECT_FALSE(b.take_just_engaged());
  }
  EXPECT_TRUE(b.update(false)) << "fifth silent tick";
  EXPECT_TRUE(b.take_just_engaged());
  EXPECT_FALSE(b.take_just_engaged()) << "reported once";
  EXPECT_TRUE(b.update(false));
  EXPECT_EQ(b.engagements(), 1);
  EXPECT_FALSE(b.update(true));
  EXPECT_FALSE(b.engaged_by_timeout());
  // A command every few ticks, always within the timeout, never brakes.
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(b.update(i % 4 == 0));
  EXPECT_EQ(b.engagements(), 1);
}

}  // namespace
}  // namespace sa::sim
