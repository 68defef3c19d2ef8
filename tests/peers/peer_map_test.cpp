// PeerMap, the team map a peer builds from every robot's chunks and
// trajectories (issue 13): chunks are placed when a trajectory of a robot in
// this peer's frame holds their keyframe, re-placed when it moves, and every
// bad input is refused with a counted, named reason and leaves the map as it
// was (nothing to write, the same voxels). No DDS, no recording: the chunks
// are synthetic.
#include "peers/peer/peer_map.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>

#include "io/dataset.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cmap_peer_map_test_" + name);
  fs::remove_all(dir);
  return dir;
}

// A 2 m x 2 m patch of flat ground 1 m below the keyframe, every 5 cm and
// off the 0.1 m voxel boundaries (so whole-metre moves keep the voxel count
// exact), shifted by `shift` so two chunks of a keyframe can differ.
map::MapChunk Chunk(RobotId robot, int index, float shift = 0.0f) {
  map::MapChunk c;
  c.robot = robot;
  c.keyframe = MakeKey(robot, index);
  c.stamp_s = index;
  c.voxel_size_m = 0.05;
  c.points_in_keyframe.resize(3, 40 * 40);
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) c.points_in_keyframe.col(40 * i + j) << 0.025f + 0.05f * i + shift, 0.025f + 0.05f * j, -0.975f;
  return c;
}

// Robot `robot`'s keyframes `indices`, 3 m apart along x (+ offset).
MapTrajectory Trajectory(RobotId robot, std::vector<int> indices, std::uint32_t sequence,
                         double offset_m = 0.0, std::uint32_t separators = 1) {
  MapTrajectory t;
  t.robot = robot;
  t.incarnation = 1;
  t.publication = sequence;
  t.num_separators = separators;
  for (int i : indices) {
    t.T_team_keyframe[MakeKey(robot, i)] =
        Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(3.0 * i + offset_m, 10.0 * robot, 0.0));
  }
  return t;
}

// The vertex count in a PLY header.
int PlyVertices(const fs::path& ply) {
  std::ifstream in(ply, std::ios::binary);
  std::string line;
  const std::regex vertex("element vertex ([0-9]+)");
  std::smatch m;
  while (std::getline(in, line) && line != "end_header") {
    if (std::regex_search(line, m, vertex)) return std::stoi(m[1]);
  }
  return -1;
}

std::unique_ptr<PeerMap> Create(const fs::path& dir) {
  PeerMapOptions options;
  options.voxel_size_m = 0.1;
  options.max_pending_chunks = 8;
  auto map = PeerMap::Create(options, /*self=*/0, "", 1.0, dir.string());
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  return std::move(map).value();
}

TEST(PeerMap, PlacesChunksOfRobotsInItsFrameAndWritesTheFiles) {
  const fs::path dir = TempDir("place");
  auto map = Create(dir);
  for (int i = 0; i < 3; ++i) map->AddChunk(Chunk(1, i));
  map->AddChunk(Chunk(2, 0));
  map->AddChunk(Chunk(3, 0));
  map->AddTrajectory(Trajectory(0, {}, 1));
  map->AddTrajectory(Trajectory(1, {0, 1, 2}, 1));
  map->AddTrajectory(Trajectory(3, {0}, 1, 0.0, /*separators=*/0));  // a frame of its own
  ASSERT_TRUE(map->WaitIdle(10.0));
  PeerMapStats s = map->stats();
  EXPECT_EQ(s.chunks_placed, 3);
  EXPECT_EQ(s.chunks_pending, 2) << "robot 2 has no trajectory yet, robot 3 is not in the frame";
  EXPECT_EQ(s.robots_in_map, (std::vector<RobotId>{0, 1}));
  // Three 2 m x 2 m patches 3 m apart on a 0.1 m grid: 20 x 20 voxels each.
  EXPECT_EQ(s.voxels, 3 * 400);
  map->AddTrajectory(Trajectory(2, {0}, 1));
  map->RequestWrite();
  ASSERT_TRUE(map->WaitIdle(10.0));
  s = map->stats();
  EXPECT_EQ(s.chunks_placed, 4);
  EXPECT_EQ(s.voxels, 4 * 400);
  EXPECT_EQ(s.writes, 1);
  EXPECT_EQ(PlyVertices(dir / "cloud.ply"), s.voxels);
  for (const char* file : {"cloud.pcd", "elevation.tif", "elevation.png"}) EXPECT_TRUE(fs::exists(dir / file)) << file;
  EXPECT_GT(s.elevation_cells, 0);
  EXPECT_EQ(s.rejected(), 0);
}

// The ROS 2 outputs' copy: made by a write only when asked for, handed over once.
TEST(PeerMap, ASnapshotAskedForIsTheNextWritesMapAndIsHandedOverOnce) {
  const fs::path dir = TempDir("snapshot");
  auto map = Create(dir);
  map->AddChunk(Chunk(1, 0));
  map->AddTrajectory(Trajectory(0, {}, 1));
  map->AddTrajectory(Trajectory(1, {0}, 1));
  map->RequestWrite();
  ASSERT_TRUE(map->WaitIdle(10.0));
  EXPECT_FALSE(map->TakeSnapshot()) << "none was asked for";
  map->RequestSnapshot();
  map->AddChunk(Chunk(1, 1));
  map->AddTrajectory(Trajectory(1, {0, 1}, 2));
  map->RequestWrite();
  ASSERT_TRUE(map->WaitIdle(10.0));
  const std::optional<MapSnapshot> snapshot = map->TakeSnapshot();
  ASSERT_TRUE(snapshot);
  EXPECT_EQ(snapshot->cloud.size(), map->stats().voxels);
  EXPECT_EQ(snapshot->elevation.num_observed(), map->stats().elevation_cells);
  EXPECT_FALSE(map->TakeSnapshot()) << "handed over once";
}

TEST(PeerMap, EveryBadInputIsCountedByNameAndLeavesTheMapUnchanged) {
  const fs::path dir = TempDir("bad");
  auto map = Create(dir);
  map->AddTrajectory(Trajectory(0, {}, 1));
  map->AddTrajectory(Trajectory(1, {0, 1, 3}, 1));
  for (int i : {0, 1, 3}) map->AddChunk(Chunk(1, i));
  map->RequestWrite();
  ASSERT_TRUE(map->WaitIdle(10.0));
  const PeerMapStats before = map->stats();
  ASSERT_EQ(before.chunks_placed, 3);
  ASSERT_EQ(before.writes, 1);

  map::MapChunk nan = Chunk(1, 4);
  nan.points_in_keyframe(1, 7) = std::numeric_limits<float>::quiet_NaN();
  map->AddChunk(nan);
  map->AddChunk(Chunk(1, 1, /*shift=*/0.3f));  // another chunk for a placed keyframe
  map->AddChunk(Chunk(1, 1));                   // the same one again: republished
  map->AddChunk(Chunk(1, 2));                   // keyframe 2: the trajectory reaches 3 without it
  MapTrajectory tilted = Trajectory(1, {0, 1, 3}, 2, /*offset_m=*/1.0);
  tilted.T_team_keyframe.begin()->second.rotation.coeffs() *= 1.1;  // not a unit quaternion
  map->AddTrajectory(tilted);
  MapTrajectory foreign = Trajectory(1, {0, 1, 3}, 3, 1.0);
  foreign.T_team_keyframe[MakeKey(2, 9)] = Pose3();
  map->AddTrajectory(foreign);
  map->AddTrajectory(Trajectory(1, {0, 1, 3}, 1, 1.0));  // older than the one applied: stale
  map->RequestWrite();
  ASSERT_TRUE(map->WaitIdle(10.0));
  const PeerMapStats after = map->stats();
  const std::map<std::string, std::int64_t> expected = {{"non_finite_point", 1},
                                                        {"duplicate_chunk", 1},
                                                        {"unknown_keyframe", 1},
                                                        {"invalid_pose", 1},
                                                        {"robot_key_mismatch", 1}};
  EXPECT_EQ(after.rejections, expected);
  EXPECT_EQ(after.chunks_republished, 1);
  EXPECT_EQ(after.trajectories_stale, 1);
  EXPECT_EQ(after.chunks_placed, before.chunks_placed);
  EXPECT_EQ(after.chunks_pending, 0);
  EXPECT_EQ(after.voxels, before.voxels);
  EXPECT_EQ(after.writes, before.writes) << "nothing changed, so nothing was written";

  // A valid move re-places the chunks and is written.
  map->AddTrajectory(Trajectory(1, {0, 1, 3}, 4, 1.0));
  map->RequestWrite();
  ASSERT_TRUE(map->WaitIdle(10.0));
  EXPECT_EQ(map->stats().writes, before.writes + 1);
  EXPECT_EQ(map->stats().voxels, before.voxels) << "moved by whole voxels";
}

TEST(PeerMap, PendingChunksAreBoundedAndFinishWritesWhatArrivedLast) {
  const fs::path dir = TempDir("pending");
  auto map = Create(dir);
  for (int i = 0; i < 10; ++i) map->AddChunk(Chunk(2, i));  // no trajectory: all wait
  ASSERT_TRUE(map->WaitIdle(10.0));
  EXPECT_EQ(map->stats().chunks_pending, 8);
  EXPECT_EQ(map->stats().rejections.at("pending_overflow"), 2);
  map->AddTrajectory(Trajectory(0, {}, 1));
  map->AddTrajectory(Trajectory(2, {0, 1, 2, 3, 4, 5, 6, 7}, 1));
  ASSERT_TRUE(map->Finish().ok());
  EXPECT_EQ(map->stats().chunks_placed, 8);
  EXPECT_EQ(map->stats().writes, 1);
  EXPECT_EQ(PlyVertices(dir / "cloud.ply"), map->stats().voxels);
}

TEST(PeerMapOptions, RejectsOutOfRangeValues) {
  PeerMapOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.scan_stride = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("scan_stride"), std::string::npos);
  o = {};
  o.voxel_size_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("voxel_size_m"), std::string::npos);
}

}  // namespace
}  // namespace cmap::peers
