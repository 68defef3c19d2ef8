#include "map/voxel_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include "synthetic_maps.h"

namespace cmap::map {
namespace {

using ::cmap::map::testing::GroundPatch;
using ::cmap::map::testing::InFrame;
using ::cmap::map::testing::MakeChunk;
using ::cmap::map::testing::PoseXyzYaw;
using ::testing::StartsWith;

VoxelMap NewMap(double voxel_size_m = 0.1) {
  VoxelMapOptions options;
  options.voxel_size_m = voxel_size_m;
  auto map = VoxelMap::Create(options);
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  return std::move(map).value();
}

Eigen::Matrix3Xf Points(std::initializer_list<Eigen::Vector3f> list) {
  Eigen::Matrix3Xf points(3, static_cast<Eigen::Index>(list.size()));
  int i = 0;
  for (const auto& p : list) points.col(i++) = p;
  return points;
}

// Two clouds hold the same voxels: positions within `tol`, same counts and robots.
void ExpectSameCloud(const VoxelCloud& a, const VoxelCloud& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_LE((a.points_in_world.col(i) - b.points_in_world.col(i)).norm(), tol) << "voxel " << i;
    EXPECT_EQ(a.point_count[i], b.point_count[i]) << "voxel " << i;
    EXPECT_EQ(a.majority_robot[i], b.majority_robot[i]) << "voxel " << i;
  }
}

// A 4 m x 4 m patch of ground around the keyframe, in its frame.
MapChunk GroundChunk(RobotId robot, int index, const Pose3& T_world_keyframe) {
  const auto flat = [](double, double) { return 0.05; };
  const Eigen::Matrix3Xf in_world = GroundPatch(T_world_keyframe.translation.x(),
                                                T_world_keyframe.translation.y(), 2.0, 0.1, flat);
  return MakeChunk(robot, index, InFrame(T_world_keyframe, in_world));
}

TEST(VoxelMapOptions, RejectsOutOfRangeValuesByName) {
  VoxelMapOptions options;
  options.voxel_size_m = 0.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("voxel_size_m"));
  EXPECT_FALSE(VoxelMap::Create(options).ok());
}

TEST(VoxelMap, PlacesAChunkAndMergesPointsOfOneVoxel) {
  VoxelMap map = NewMap();
  // At x = 10, yaw 90 degrees: keyframe (1, 0, 0) -> world (10, 1, 0).
  const MapChunk chunk =
      MakeChunk(0, 1, Points({{1.01f, 0.02f, 0.05f}, {1.03f, 0.06f, 0.05f}, {3.0f, 0.05f, 0.05f}}));
  ASSERT_TRUE(map.AddChunk(chunk, PoseXyzYaw(10, 0, 0, M_PI / 2)).ok());
  EXPECT_EQ(map.num_chunks(), 1);
  EXPECT_EQ(map.num_points(), 3);
  ASSERT_EQ(map.num_voxels(), 2);
  const VoxelCloud cloud = map.Cloud();
  ASSERT_EQ(cloud.size(), 2);
  // Sorted by voxel: world y index 10 (x = 9.96) before y index 30.
  EXPECT_NEAR(cloud.points_in_world(0, 0), 10 - 0.04, 1e-5);
  EXPECT_NEAR(cloud.points_in_world(1, 0), 1.02, 1e-5);
  EXPECT_NEAR(cloud.points_in_world(2, 0), 0.05, 1e-5);
  EXPECT_EQ(cloud.point_count[0], 2);
  EXPECT_EQ(cloud.point_count[1], 1);
  EXPECT_NEAR(cloud.points_in_world(1, 1), 3.0, 1e-5);
}

TEST(VoxelMap, AVoxelBelongsToTheRobotWithMostPointsInIt) {
  VoxelMap map = NewMap();
  const Eigen::Vector3f p(0.05f, 0.05f, 0.05f);
  ASSERT_TRUE(map.AddChunk(MakeChunk(3, 1, Points({p})), Pose3::Identity()).ok());
  ASSERT_TRUE(map.AddChunk(MakeChunk(1, 1, Points({p, p})), Pose3::Identity()).ok());
  ASSERT_TRUE(map.AddChunk(MakeChunk(2, 1, Points({p, p})), Pose3::Identity()).ok());
  ASSERT_TRUE(map.AddChunk(MakeChunk(4, 1, Points({p})), Pose3::Identity()).ok());
  const VoxelCloud cloud = map.Cloud();
  ASSERT_EQ(cloud.size(), 1);
  EXPECT_EQ(cloud.point_count[0], 6);
  EXPECT_EQ(cloud.majority_robot[0], 1);  // tie 1 vs 2 (two points each): the lower id
}

TEST(VoxelMap, RefusesDuplicateBadAndBadlyPlacedChunksWithoutChange) {
  VoxelMap map = NewMap();
  ASSERT_TRUE(map.AddChunk(GroundChunk(0, 1, Pose3::Identity()), Pose3::Identity()).ok());
  const VoxelCloud before = map.Cloud();

  const Status duplicate =
      map.AddChunk(GroundChunk(0, 1, Pose3::Identity()), PoseXyzYaw(1, 0, 0, 0));
  EXPECT_THAT(duplicate.message(), StartsWith("duplicate_chunk:"));

  MapChunk with_nan = GroundChunk(0, 2, Pose3::Identity());
  with_nan.points_in_keyframe(2, 17) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(map.AddChunk(with_nan, Pose3::Identity()).message(), StartsWith("non_finite_point:"));

  Pose3 not_unit = PoseXyzYaw(1, 0, 0, 0.3);
  not_unit.rotation.coeffs() *= 0.9;
  EXPECT_THAT(map.AddChunk(GroundChunk(0, 3, Pose3::Identity()), not_unit).message(),
              StartsWith("invalid_pose:"));

  EXPECT_EQ(map.rejections()[MapRejection::kDuplicateChunk], 1);
  EXPECT_EQ(map.rejections()[MapRejection::kNonFinitePoint], 1);
  EXPECT_EQ(map.rejections()[MapRejection::kInvalidPose], 1);
  EXPECT_EQ(map.rejections().total(), 3);
  EXPECT_EQ(map.num_chunks(), 1);
  ExpectSameCloud(map.Cloud(), before, 0.0);
  EXPECT_TRUE(map.ChunkPose(MakeKey(0, 1))->translation.isZero());
}

TEST(VoxelMap, ReplacesOnlyChunksThatMovedBeyondTheThresholds) {
  VoxelMap map = NewMap();
  const Pose3 a = PoseXyzYaw(0, 0, 0, 0), b = PoseXyzYaw(5, 0, 0, 0), c = PoseXyzYaw(10, 0, 0, 0);
  ASSERT_TRUE(map.AddChunk(GroundChunk(0, 1, a), a).ok());
  ASSERT_TRUE(map.AddChunk(GroundChunk(0, 2, b), b).ok());
  ASSERT_TRUE(map.AddChunk(GroundChunk(1, 1, c), c).ok());
  // a: 10 cm and 0.05 rad (moves); b: 1 cm (below 2 cm, stays); c: 0.01 rad (moves).
  const Pose3 a_new = PoseXyzYaw(0.1, 0, 0, 0.05), b_new = PoseXyzYaw(5.01, 0, 0, 0),
              c_new = PoseXyzYaw(10, 0, 0, 0.01);
  const auto summary =
      map.UpdatePoses({{MakeKey(0, 1), a_new}, {MakeKey(0, 2), b_new}, {MakeKey(1, 1), c_new}});
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->moved, 2);
  EXPECT_EQ(summary->unchanged, 1);
  EXPECT_EQ(summary->unknown, 0);
  EXPECT_NEAR(map.ChunkPose(MakeKey(0, 2))->translation.x(), 5.0, 1e-12);

  // The incremental map equals one built from scratch at the poses used.
  VoxelMap fresh = NewMap();
  ASSERT_TRUE(fresh.AddChunk(GroundChunk(0, 1, a), a_new).ok());
  ASSERT_TRUE(fresh.AddChunk(GroundChunk(0, 2, b), b).ok());
  ASSERT_TRUE(fresh.AddChunk(GroundChunk(1, 1, c), c_new).ok());
  ExpectSameCloud(map.Cloud(), fresh.Cloud(), 1e-5);
  EXPECT_EQ(map.num_points(), fresh.num_points());
}

TEST(VoxelMap, MovingChunksAwayAndBackRestoresTheCloud) {
  VoxelMap map = NewMap();
  for (int i = 0; i < 5; ++i) {
    const Pose3 T = PoseXyzYaw(1.5 * i, 0, 0, 0.1 * i);
    ASSERT_TRUE(map.AddChunk(GroundChunk(i % 2, i, T), T).ok());
  }
  const VoxelCloud before = map.Cloud();
  for (int round = 0; round < 20; ++round) {
    std::map<Key, Pose3> poses;
    for (int i = 0; i < 5; ++i) {
      const double shift = (round % 2 == 0) ? 0.37 : 0.0;
      poses[MakeKey(i % 2, i)] = PoseXyzYaw(1.5 * i + shift, shift, 0, 0.1 * i + shift);
    }
    ASSERT_EQ(map.UpdatePoses(poses)->moved, 5);
  }
  ExpectSameCloud(map.Cloud(), before, 1e-5);
}

// Moves of a voxel or more of most of the map bin every point anew (sorted,
// not found one by one): the same cloud as placing the chunks there, robots
// and counts included, and later small moves still re-place incrementally.
TEST(VoxelMap, ReplacingMostOfTheMapByAVoxelOrMoreGivesTheCloudOfPlacingItThere) {
  VoxelMap map = NewMap();
  std::vector<Pose3> placed, moved;
  for (int i = 0; i < 6; ++i) {
    placed.push_back(PoseXyzYaw(-3.0 + 1.2 * i, 0.5 * i, 0, 0.2 * i));
    moved.push_back(PoseXyzYaw(-3.0 + 1.2 * i + 0.8, 0.5 * i - 1.1, 0.3, 0.2 * i + 0.05));
    ASSERT_TRUE(map.AddChunk(GroundChunk(i % 3, i, placed[i]), placed[i]).ok());
  }
  std::map<Key, Pose3> poses;
  for (int i = 0; i < 6; ++i) poses[MakeKey(i % 3, i)] = moved[i];
  ASSERT_EQ(map.UpdatePoses(poses)->moved, 6);
  VoxelMap fresh = NewMap();
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(fresh.AddChunk(GroundChunk(i % 3, i, placed[i]), moved[i]).ok());
  ExpectSameCloud(map.Cloud(), fresh.Cloud(), 1e-5);
  EXPECT_EQ(map.num_voxels(), fresh.num_voxels());
  EXPECT_EQ(map.num_points(), fresh.num_points());
  // One chunk back by 5 cm: the incremental path, on the rebuilt voxels.
  const Key one = MakeKey(0, 3);
  poses = {{one, PoseXyzYaw(-3.0 + 3.6 + 0.75, 1.5 - 1.1, 0.3, 0.65)}};
  ASSERT_EQ(map.UpdatePoses(poses)->moved, 1);
  VoxelMap fresh_again = NewMap();
  for (int i = 0; i < 6; ++i) {
    const Pose3 T = i == 3 ? poses.at(one) : moved[i];
    ASSERT_TRUE(fresh_again.AddChunk(GroundChunk(i % 3, i, placed[i]), T).ok());
  }
  ExpectSameCloud(map.Cloud(), fresh_again.Cloud(), 1e-5);
  EXPECT_EQ(map.num_voxels(), fresh_again.num_voxels());
}

TEST(VoxelMap, CountsPosesForUnknownKeyframesAndIgnoresThem) {
  VoxelMap map = NewMap();
  ASSERT_TRUE(map.AddChunk(GroundChunk(0, 1, Pose3::Identity()), Pose3::Identity()).ok());
  const VoxelCloud before = map.Cloud();
  const auto summary = map.UpdatePoses(
      {{MakeKey(0, 9), PoseXyzYaw(3, 0, 0, 0)}, {MakeKey(5, 1), PoseXyzYaw(4, 0, 0, 0)}});
  ASSERT_TRUE(summary.ok());
  EXPECT_EQ(summary->unknown, 2);
  EXPECT_EQ(summary->moved, 0);
  EXPECT_EQ(map.rejections()[MapRejection::kUnknownKeyframe], 2);
  ExpectSameCloud(map.Cloud(), before, 0.0);
}

TEST(VoxelMap, APoseUpdateWithANonUnitQuaternionMovesNothing) {
  VoxelMap map = NewMap();
  ASSERT_TRUE(map.AddChunk(GroundChunk(0, 1, Pose3::Identity()), Pose3::Identity()).ok());
  ASSERT_TRUE(map.AddChunk(GroundChunk(0, 2, Pose3::Identity()), Pose3::Identity()).ok());
  const VoxelCloud before = map.Cloud();
  Pose3 not_unit = PoseXyzYaw(1, 0, 0, 0);
  not_unit.rotation = Eigen::Quaterniond(0.5, 0.5, 0.5, 0.6);
  const auto result =
      map.UpdatePoses({{MakeKey(0, 1), PoseXyzYaw(2, 0, 0, 0)}, {MakeKey(0, 2), not_unit}});
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(result.status().message(), StartsWith("invalid_pose:"));
  EXPECT_EQ(map.rejections()[MapRejection::kInvalidPose], 1);
  EXPECT_TRUE(map.ChunkPose(MakeKey(0, 1))->translation.isZero());
  ExpectSameCloud(map.Cloud(), before, 0.0);
}

// One lap of a 16 m square, a keyframe per metre, each seeing the 10 m x 10 m
// of rolling ground around it (a point per 0.1 m column, as a chunk
// downsampled on the map's grid has), placed with 1 cm pose errors. Chunk
// points are centroids of several returns (3 cm lidar noise, averaged): 1.5 cm
// noise. With 2 cm the second lap added 8.3 %: noise reaching voxel layers
// the first lap missed is what grows, not the area.
void DriveLap(VoxelMap& map, int lap, std::mt19937& rng) {
  const auto terrain = [](double x, double y) { return 0.3 * std::sin(x / 3) * std::cos(y / 4); };
  std::normal_distribution<double> pose_noise(0.0, 0.01);
  for (int k = 0; k < 64; ++k) {
    const int side = k / 16, s = k % 16;
    const double x = side == 0 ? s : side == 1 ? 16 : side == 2 ? 16 - s : 0;
    const double y = side == 0 ? 0 : side == 1 ? s : side == 2 ? 16 : 16 - s;
    const Pose3 T_true = PoseXyzYaw(x, y, terrain(x, y), side * M_PI / 2);
    const Eigen::Matrix3Xf in_world =
        GroundPatch(x + 0.05, y + 0.05, 5.0, 0.1, terrain, 0.015, &rng);
    Pose3 T_placed = T_true;
    T_placed.translation += Eigen::Vector3d(pose_noise(rng), pose_noise(rng), pose_noise(rng));
    const MapChunk chunk = MakeChunk(0, lap * 64 + k, InFrame(T_true, in_world));
    ASSERT_TRUE(map.AddChunk(chunk, T_placed).ok());
  }
}

TEST(VoxelMap, DoublingARunOverTheSameAreaGrowsTheVoxelsByLessThanTenPercent) {
  std::mt19937 rng(7);
  VoxelMap map = NewMap();
  DriveLap(map, 0, rng);
  const int one_lap = map.num_voxels();
  DriveLap(map, 1, rng);
  const int two_laps = map.num_voxels();
  EXPECT_EQ(map.num_points(), 2 * 64 * 101 * 101);
  EXPECT_LT(two_laps, 1.10 * one_lap) << "one lap " << one_lap << ", two laps " << two_laps;
  EXPECT_GT(two_laps, one_lap) << "noise reaches a few new voxels";
  std::cout << "one lap " << one_lap << " voxels, two laps " << two_laps << "\n";
}

}  // namespace
}  // namespace cmap::map
