// What a peer writes: estimate.tum carries the recording's stamps, so it
// associates with groundtruth.tum directly, and a g2o team's indices.
#include "io/key_stamps.h"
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

// Writes the estimate with vertex i stamped 1e9 + period_s * i (a recording
// on an absolute clock), or no stamps when period_s is 0.
StatusOr<Trajectory> WriteAndRead(const RobotSubgraph& sub, double period_s,
                                  const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::create_directories(dir);
  const PeerPaths paths = MakePeerPaths(dir.string());
  std::map<Key, Pose3> estimate(sub.inner.poses().begin(), sub.inner.poses().end());
  estimate[MakeKey(sub.robot + 1, 0)] = Pose3::Identity();  // another robot's pose: not written
  std::map<Key, double> stamps;
  if (period_s > 0) {
    for (const auto& [key, pose] : estimate) stamps[key] = 1e9 + period_s * static_cast<double>(KeyIndex(key));
  }
  std::filesystem::remove(paths.vertex_stamps_csv);
  const Status written = WriteEstimate(paths, sub, estimate, stamps);
  if (!written.ok()) return written;
  auto read_stamps = ReadKeyStamps(paths.vertex_stamps_csv);
  if (period_s > 0) {
    EXPECT_TRUE(read_stamps.ok()) << read_stamps.status().ToString();
    if (read_stamps.ok()) {
      EXPECT_EQ(read_stamps->size(), 3u);  // own vertices only
      for (const auto& [key, t] : *read_stamps) EXPECT_DOUBLE_EQ(t, stamps.at(key));
    }
  } else {
    EXPECT_FALSE(read_stamps.ok());  // none written without stamps
  }
  return ReadTum(paths.estimate_tum);
}

TEST(PeerOutputs, EstimateStampsAreTheRecordingsStamps) {
  auto tum = WriteAndRead(ThreePoses(2), 0.5, "cmap_peer_outputs_stamps");
  ASSERT_TRUE(tum.ok()) << tum.status().ToString();
  ASSERT_EQ(tum->size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR((*tum)[i].stamp_s, 1e9 + 0.5 * static_cast<double>(4 + i), 1e-6);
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
