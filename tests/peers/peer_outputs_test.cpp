// What a peer writes: estimate.tum carries the recording's stamps, so it
// associates with groundtruth.tum directly, and a g2o team's indices.
#include "peers/peer/peer_outputs.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "io/trajectory_io.h"

namespace cmap::peers {
namespace {

RobotSubgraph ThreePoses(RobotId robot) {
  RobotSubgraph sub;
  sub.robot = robot;
  for (std::uint64_t i = 4; i < 7; ++i) {
    EXPECT_TRUE(sub.inner
                    .AddPose(MakeKey(robot, i), Pose3(Eigen::Quaterniond::Identity(),
                                                      Eigen::Vector3d(double(i), 0, 0)))
                    .ok());
  }
  return sub;
}

StatusOr<Trajectory> WriteAndRead(const RobotSubgraph& sub, double period_s,
                                  const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::create_directories(dir);
  const PeerPaths paths = MakePeerPaths(dir.string());
  std::map<Key, Pose3> estimate(sub.inner.poses().begin(), sub.inner.poses().end());
  estimate[MakeKey(sub.robot + 1, 0)] = Pose3::Identity();  // another robot's pose: not written
  const Status written = WriteEstimate(paths, sub, estimate, period_s);
  if (!written.ok()) return written;
  return ReadTum(paths.estimate_tum);
}

TEST(PeerOutputs, EstimateStampsAreTheRecordingsStamps) {
  auto tum = WriteAndRead(ThreePoses(2), 0.5, "cmap_peer_outputs_stamps");
  ASSERT_TRUE(tum.ok()) << tum.status().ToString();
  ASSERT_EQ(tum->size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ((*tum)[i].stamp_s, 0.5 * static_cast<double>(4 + i));
    EXPECT_DOUBLE_EQ((*tum)[i].T_world_body.translation.x(), static_cast<double>(4 + i));
  }
}

TEST(PeerOutputs, WithoutARecordingTheStampIsTheIndex) {
  auto tum = WriteAndRead(ThreePoses(1), 0.0, "cmap_peer_outputs_indices");
  ASSERT_TRUE(tum.ok()) << tum.status().ToString();
  ASSERT_EQ(tum->size(), 3u);
  EXPECT_DOUBLE_EQ(tum->front().stamp_s, 4.0);
  EXPECT_DOUBLE_EQ(tum->back().stamp_s, 6.0);
}

}  // namespace
}  // namespace cmap::peers
