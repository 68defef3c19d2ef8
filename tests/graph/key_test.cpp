#include "graph/key.h"

#include <gtest/gtest.h>

namespace cmap {
namespace {

TEST(Key, MatchesGtsamSymbolValuesFromTheDatasets) {
  // Values quoted in multirobot_distributed_mapper/README.md.
  EXPECT_EQ(MakeKey(0, 0), 6989586621679009792ULL);
  EXPECT_EQ(MakeKey(1, 0), 7061644215716937728ULL);
  EXPECT_EQ(KeyRobot(6989586621679009793ULL), 0);
  EXPECT_EQ(KeyIndex(6989586621679009793ULL), 1u);
}

TEST(Key, RobotsBeyond26UseUpperCase) {
  EXPECT_EQ(RobotChar(25), 'z');
  EXPECT_EQ(RobotChar(26), 'A');
  EXPECT_EQ(RobotChar(48), 'W');
  EXPECT_FALSE(RobotChar(52).has_value());
  EXPECT_FALSE(RobotChar(-1).has_value());
  for (int r = 0; r < kMaxRobots; ++r) {
    const Key k = MakeKey(r, 12345);
    EXPECT_EQ(KeyRobot(k), r);
    EXPECT_EQ(KeyIndex(k), 12345u);
  }
}

TEST(Key, PlainIdsAndBaseHaveNoRobot) {
  EXPECT_FALSE(KeyRobot(42).has_value());
  EXPECT_FALSE(KeyRobot(kEnuBaseKey).has_value());
  EXPECT_EQ(KeyToString(42), "42");
  EXPECT_EQ(KeyToString(MakeKey(1, 17)), "b17");
  EXPECT_EQ(KeyToString(kEnuBaseKey), "enu");
}

}  // namespace
}  // namespace cmap
