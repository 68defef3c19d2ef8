// The team map's topics on DdsTransport over loopback UDP (issue 13): a late
// joiner gets every chunk and only each robot's newest trajectory (transient
// local, keep-last 1 per robot), bytes are counted per topic, and malformed
// samples from a raw participant are dropped and counted by topic and reason.
// Domain 156.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <limits>
#include <set>
#include <thread>

#include "MappingPubSubTypes.h"
#include "dds_test_util.h"
#include "peers/dds/conversions.h"
#include "peers/dds/dds_transport.h"
#include "raw_participant.h"
#include "wait_for.h"

namespace cmap::peers {
namespace {

using testing::WaitFor;

// One domain per test: ctest runs them in parallel, and a test's chunks must
// not reach the other's readers.
constexpr int kLateJoinerDomain = 156;
constexpr int kMalformedDomain = 158;

using testing::Loopback;
using testing::Open;

map::MapChunk Chunk(RobotId robot, int index, int points) {
  map::MapChunk c;
  c.robot = robot;
  c.keyframe = MakeKey(robot, index);
  c.stamp_s = index;
  c.voxel_size_m = 0.2;
  c.points_in_keyframe = Eigen::Matrix3Xf::Random(3, points) * 10.0f;
  return c;
}

MapTrajectory Trajectory(RobotId robot, std::uint32_t sequence, int keys) {
  MapTrajectory t;
  t.robot = robot;
  t.incarnation = 1;
  t.round = sequence;
  t.publication = sequence;
  t.num_separators = 1;
  for (int i = 0; i < keys; ++i) {
    t.T_team_keyframe[MakeKey(robot, i)] =
        Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, sequence, 0.0));
  }
  return t;
}

TEST(MapTopics, ALateJoinerGetsEveryChunkAndTheNewestTrajectory) {
  auto a = Open(0, kLateJoinerDomain);
  ASSERT_TRUE(a);
  for (int i = 0; i < 5; ++i) a->PublishMapChunk(Chunk(0, i, 2000));  // 24 kB each: fragmented
  for (std::uint32_t s = 1; s <= 3; ++s) a->PublishMapTrajectory(Trajectory(0, s, 5));
  auto b = Open(1, kLateJoinerDomain);
  ASSERT_TRUE(b);
  std::vector<map::MapChunk> chunks;
  std::vector<MapTrajectory> trajectories;
  ASSERT_TRUE(WaitFor([&] {
    for (auto& c : b->TakeMapChunks()) chunks.push_back(std::move(c));
    for (auto& t : b->TakeMapTrajectories()) trajectories.push_back(std::move(t));
    return chunks.size() == 5 && !trajectories.empty();
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // nothing more may come
  for (auto& t : b->TakeMapTrajectories()) trajectories.push_back(std::move(t));
  ASSERT_EQ(trajectories.size(), 1u);
  EXPECT_EQ(trajectories[0].publication, 3u) << "keep-last 1: only the newest";
  EXPECT_EQ(trajectories[0].T_team_keyframe.at(MakeKey(0, 4)).translation.y(), 3.0);
  std::set<Key> keys;
  for (const map::MapChunk& c : chunks) {
    keys.insert(c.keyframe);
    EXPECT_EQ(c.size(), 2000);
  }
  EXPECT_EQ(keys.size(), 5u);
  const auto stats = a->stats();
  EXPECT_EQ(stats.at("cmap/map_chunks").samples_sent, 5u);
  EXPECT_GT(stats.at("cmap/map_chunks").bytes_sent, 5u * 2000 * 12);
  EXPECT_EQ(stats.at("cmap/map_trajectories").samples_sent, 3u);
  EXPECT_GT(b->stats().at("cmap/map_chunks").bytes_received, 5u * 2000 * 12);
}

TEST(MapTopics, MalformedChunksAndTrajectoriesAreDroppedAndCountedByReason) {
  const DdsOptions options = Loopback(kMalformedDomain);
  auto b = Open(1, kMalformedDomain);
  ASSERT_TRUE(b);
  testing::RawParticipant bad(2, options);
  const TopicQos chunk_qos = MapChunksQos(), trajectory_qos = MapTrajectoriesQos();
  ASSERT_TRUE(bad.WaitForReaders<idl::MapChunkPubSubType>(chunk_qos, 1, 5.0));
  ASSERT_TRUE(bad.WaitForReaders<idl::MapTrajectoryPubSubType>(trajectory_qos, 1, 5.0));
  idl::MapChunk nan = ToIdl(Chunk(2, 1, 10));
  nan.points_xyz()[5] = std::numeric_limits<float>::quiet_NaN();
  idl::MapChunk truncated = ToIdl(Chunk(2, 2, 10));
  truncated.points_xyz().pop_back();
  idl::MapChunk stranger = ToIdl(Chunk(2, 3, 10));
  stranger.robot(9);
  stranger.keyframe(MakeKey(9, 3));
  idl::MapTrajectory tilted = ToIdl(Trajectory(2, 1, 3));
  tilted.poses()[6] = 2.0;  // qw: not a unit quaternion
  ASSERT_TRUE(bad.Write<idl::MapChunkPubSubType>(chunk_qos, nan));
  ASSERT_TRUE(bad.Write<idl::MapChunkPubSubType>(chunk_qos, truncated));
  ASSERT_TRUE(bad.Write<idl::MapChunkPubSubType>(chunk_qos, stranger));
  ASSERT_TRUE(bad.Write<idl::MapChunkPubSubType>(chunk_qos, ToIdl(Chunk(2, 4, 10))));
  ASSERT_TRUE(bad.Write<idl::MapTrajectoryPubSubType>(trajectory_qos, tilted));
  std::vector<map::MapChunk> chunks;
  EXPECT_TRUE(WaitFor([&] {
    for (auto& c : b->TakeMapChunks()) chunks.push_back(std::move(c));
    b->TakeMapTrajectories();
    return b->samples_rejected() >= 4 && !chunks.empty();
  }));
  ASSERT_EQ(chunks.size(), 1u);
  EXPECT_EQ(chunks[0].keyframe, MakeKey(2, 4));
  const std::map<std::string, std::uint64_t> expected = {
      {"cmap/map_chunks/non_finite_point", 1},
      {"cmap/map_chunks/truncated", 1},
      {"cmap/map_chunks/unknown_robot", 1},
      {"cmap/map_trajectories/invalid_pose", 1}};
  EXPECT_EQ(b->rejections_by_reason(), expected);
  EXPECT_EQ(b->stats().at("cmap/map_chunks").samples_rejected, 3u);
}

}  // namespace
}  // namespace cmap::peers
