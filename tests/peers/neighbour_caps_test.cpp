// NeighbourCaps on its own, with a made-up clock: the instance cap counts
// distinct instances per topic and robot, the byte budget refills at its
// rate up to its burst, and every refusal is counted by topic and robot.
#include "peers/dds/neighbour_caps.h"

#include <gtest/gtest.h>

namespace cmap::peers {
namespace {

NeighbourCaps::InstanceId Instance(int n) {
  NeighbourCaps::InstanceId id{};
  id[0] = static_cast<std::uint8_t>(n);
  id[1] = static_cast<std::uint8_t>(n >> 8);
  return id;
}

TEST(NeighbourCaps, CountsDistinctInstancesPerTopicAndRobot) {
  NeighbourCaps caps({3, 1e9, 1.0});
  std::string why;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(caps.Admit("cmap/landmarks", 2, Instance(i), 10, 0.0, &why));
  EXPECT_FALSE(caps.Admit("cmap/landmarks", 2, Instance(3), 10, 0.0, &why));
  EXPECT_EQ(why, "cap_instances");
  EXPECT_TRUE(caps.Admit("cmap/landmarks", 2, Instance(1), 10, 0.0, &why)) << "a held instance may be replaced";
  EXPECT_TRUE(caps.Admit("cmap/landmarks", 1, Instance(3), 10, 0.0, &why)) << "another robot's budget";
  EXPECT_TRUE(caps.Admit("cmap/map_chunks", 2, Instance(3), 10, 0.0, &why)) << "another topic's budget";
  EXPECT_FALSE(caps.Admit("cmap/landmarks", 2, Instance(4), 10, 0.0, &why));
  EXPECT_EQ(caps.hits().at("cmap/landmarks/robot2"), 2u);
  EXPECT_EQ(caps.hits().size(), 1u);
}

TEST(NeighbourCaps, TheByteBudgetRefillsAtItsRateUpToItsBurst) {
  NeighbourCaps caps({1000, 100.0, 2.0});  // 100 B/s, 200 B burst
  std::string why;
  EXPECT_TRUE(caps.Admit("t", 1, Instance(0), 150, 0.0, &why));
  EXPECT_FALSE(caps.Admit("t", 1, Instance(0), 100, 0.0, &why)) << "50 B left";
  EXPECT_EQ(why, "cap_bytes_per_s");
  EXPECT_TRUE(caps.Admit("t", 1, Instance(0), 100, 0.5, &why)) << "refilled to 100 B";
  EXPECT_TRUE(caps.Admit("t", 2, Instance(0), 200, 0.5, &why)) << "each robot has its own bucket";
  EXPECT_FALSE(caps.Admit("t", 1, Instance(0), 1, 0.5, &why));
  EXPECT_TRUE(caps.Admit("t", 1, Instance(0), 200, 100.0, &why)) << "refills to the burst, no more";
  EXPECT_FALSE(caps.Admit("t", 1, Instance(0), 1, 100.0, &why));
  EXPECT_TRUE(caps.Admit("t", 1, Instance(0), 5000, 102.0, &why)) << "a sample over the burst passes when full";
  EXPECT_FALSE(caps.Admit("t", 1, Instance(0), 1, 102.0, &why));
}

TEST(NeighbourCaps, OptionsAreValidated) {
  std::string why;
  EXPECT_TRUE(NeighbourCapOptions{}.IsValid(&why));
  EXPECT_FALSE((NeighbourCapOptions{0, 1.0, 1.0}.IsValid(&why)));
  EXPECT_FALSE((NeighbourCapOptions{1, 0.0, 1.0}.IsValid(&why)));
}

}  // namespace
}  // namespace cmap::peers
