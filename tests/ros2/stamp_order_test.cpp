// peers/ros2/stamp_order: stamps going backwards, or repeating, are refused per topic.
#include "peers/ros2/stamp_order.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace cmap::peers::ros2 {
namespace {

using ::testing::StartsWith;

TEST(StampOrder, AcceptsIncreasingStampsPerTopicAndRefusesTheRest) {
  StampOrder order;
  EXPECT_TRUE(order.Accept("rt/a/points", 10.0).ok());
  EXPECT_TRUE(order.Accept("rt/a/points", 10.1).ok());
  EXPECT_TRUE(order.Accept("rt/a/odom", 5.0).ok());  // another topic has its own order
  EXPECT_THAT(order.Accept("rt/a/points", 10.05).message(), StartsWith("stamp_backwards: "));
  EXPECT_THAT(order.Accept("rt/a/points", 10.1).message(), StartsWith("stamp_backwards: "));
  EXPECT_THAT(order.Accept("rt/a/points", std::nan("")).message(), StartsWith("stamp_backwards: "));
  // A refused stamp is not remembered: the next one is judged against 10.1.
  EXPECT_TRUE(order.Accept("rt/a/points", 10.2).ok());
}

}  // namespace
}  // namespace cmap::peers::ros2
