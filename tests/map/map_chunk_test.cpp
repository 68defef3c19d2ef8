#include "map/map_chunk.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "synthetic_maps.h"

namespace cmap::map {
namespace {

using ::cmap::map::testing::MakeChunk;
using ::cmap::map::testing::PoseXyzYaw;
using ::testing::HasSubstr;
using ::testing::StartsWith;

ScanCloud Cloud(std::vector<Eigen::Vector3f> points) {
  ScanCloud cloud;
  cloud.xyz.resize(3, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) cloud.xyz.col(i) = points[i];
  return cloud;
}

void ExpectPointNear(const Eigen::Vector3f& actual, const Eigen::Vector3f& expected, double tol) {
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(actual[a], expected[a], tol) << "axis " << a;
}

TEST(BuildMapChunk, MergesScansIntoTheKeyframeFrame) {
  // Scan b sits 2 m ahead of the keyframe, turned by 90 degrees: its point
  // (1, 0, 0) is at (2, 1, 0) in the keyframe frame.
  const ScanCloud a = Cloud({{1.0f, 0.0f, 0.0f}});
  const ScanCloud b = Cloud({{1.0f, 0.0f, 0.0f}});
  const std::vector<ScanInKeyframe> scans = {{&a, Pose3::Identity()},
                                             {&b, PoseXyzYaw(2, 0, 0, M_PI / 2)}};
  const auto chunk = BuildMapChunk(1, MakeKey(1, 7), 3.5, scans, {});
  ASSERT_TRUE(chunk.ok()) << chunk.status().ToString();
  EXPECT_EQ(chunk->robot, 1);
  EXPECT_EQ(chunk->keyframe, MakeKey(1, 7));
  EXPECT_EQ(chunk->stamp_s, 3.5);
  ASSERT_EQ(chunk->size(), 2);
  EXPECT_FALSE(chunk->has_rgb());
  // Sorted by voxel: x index 10 before 20.
  ExpectPointNear(chunk->points_in_keyframe.col(0), {1, 0, 0}, 1e-6);
  ExpectPointNear(chunk->points_in_keyframe.col(1), {2, 1, 0}, 1e-6);
}

TEST(BuildMapChunk, OneCentroidAndMeanColourPerVoxel) {
  ScanCloud scan = Cloud({{1.01f, 1.01f, 0.01f}, {1.09f, 1.03f, 0.05f}, {1.05f, 1.08f, 0.09f}});
  scan.rgb.resize(3, 3);
  scan.rgb << 0, 30, 60, 10, 10, 10, 255, 255, 254;
  const std::vector<ScanInKeyframe> scans = {{&scan, Pose3::Identity()}};
  const auto chunk = BuildMapChunk(0, MakeKey(0, 1), 0.0, scans, {});
  ASSERT_TRUE(chunk.ok()) << chunk.status().ToString();
  ASSERT_EQ(chunk->size(), 1);
  ExpectPointNear(chunk->points_in_keyframe.col(0), {1.05f, 1.04f, 0.05f}, 1e-6);
  ASSERT_TRUE(chunk->has_rgb());
  EXPECT_EQ(chunk->rgb(0, 0), 30);
  EXPECT_EQ(chunk->rgb(1, 0), 10);
  EXPECT_EQ(chunk->rgb(2, 0), 255);  // 254.67 rounds up
}

TEST(BuildMapChunk, DropsNonFiniteAndOutOfRangePointsAboutTheScanOrigin) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Ranges about the scan origin, which sits 10 m from the keyframe: 0.2 m
  // (the robot's body) and 50 m are dropped, 5 m kept.
  const ScanCloud scan = Cloud({{0.2f, 0, 0}, {nan, 0, 0}, {5, 0, 0}, {50, 0, 0}});
  const std::vector<ScanInKeyframe> scans = {{&scan, PoseXyzYaw(10, 0, 0, 0)}};
  MapChunkOptions options;
  options.min_range_m = 0.5;
  options.max_range_m = 40.0;
  const auto chunk = BuildMapChunk(0, MakeKey(0, 1), 0.0, scans, options);
  ASSERT_TRUE(chunk.ok()) << chunk.status().ToString();
  ASSERT_EQ(chunk->size(), 1);
  ExpectPointNear(chunk->points_in_keyframe.col(0), {15, 0, 0}, 1e-6);
}

TEST(BuildMapChunk, KeepsColourOnlyWhenEveryScanHasIt) {
  ScanCloud coloured = Cloud({{1, 0, 0}});
  coloured.rgb = Eigen::Matrix<std::uint8_t, 3, 1>(1, 2, 3);
  const ScanCloud plain = Cloud({{2, 0, 0}});
  const std::vector<ScanInKeyframe> scans = {{&coloured, Pose3::Identity()},
                                             {&plain, Pose3::Identity()}};
  const auto chunk = BuildMapChunk(0, MakeKey(0, 1), 0.0, scans, {});
  ASSERT_TRUE(chunk.ok()) << chunk.status().ToString();
  EXPECT_EQ(chunk->size(), 2);
  EXPECT_FALSE(chunk->has_rgb());
}

TEST(BuildMapChunk, FailsWithoutUsablePointsOrOnBadInput) {
  const ScanCloud near_only = Cloud({{0.1f, 0, 0}});
  const std::vector<ScanInKeyframe> near = {{&near_only, Pose3::Identity()}};
  const auto empty = BuildMapChunk(0, MakeKey(0, 1), 0.0, near, {});
  ASSERT_FALSE(empty.ok());
  EXPECT_THAT(empty.status().message(), StartsWith("empty:"));
  EXPECT_FALSE(BuildMapChunk(0, MakeKey(0, 1), 0.0, {}, {}).ok());

  const std::vector<ScanInKeyframe> null_scan = {{nullptr, Pose3::Identity()}};
  EXPECT_THAT(BuildMapChunk(0, MakeKey(0, 1), 0.0, null_scan, {}).status().message(),
              HasSubstr("null"));

  const ScanCloud scan = Cloud({{1, 0, 0}});
  Pose3 not_unit = Pose3::Identity();
  not_unit.rotation.coeffs() *= 1.1;
  const std::vector<ScanInKeyframe> bad_pose = {{&scan, not_unit}};
  EXPECT_THAT(BuildMapChunk(0, MakeKey(0, 1), 0.0, bad_pose, {}).status().message(),
              StartsWith("invalid_pose:"));

  MapChunkOptions bad_options;
  bad_options.voxel_size_m = 0.0;
  const std::vector<ScanInKeyframe> ok_scan = {{&scan, Pose3::Identity()}};
  EXPECT_THAT(BuildMapChunk(0, MakeKey(0, 1), 0.0, ok_scan, bad_options).status().message(),
              HasSubstr("voxel_size_m"));
}

// A valid three-point chunk of robot 2 that each case below spoils in one way.
MapChunk ValidChunk() {
  Eigen::Matrix3Xf points(3, 3);
  points << 0, 1, 2, 0, 0, 0, 0, 0, 0;
  return MakeChunk(2, 5, points);
}

struct BadChunkCase {
  const char* name;
  std::function<void(MapChunk&)> spoil;
  MapRejection reason;
};

TEST(ValidateMapChunk, NamesTheReasonOfEachBadChunk) {
  MapChunkLimits limits;
  limits.max_points = 3;
  ASSERT_TRUE(ValidateMapChunk(ValidChunk(), limits).ok());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<BadChunkCase> cases = {
      {"empty", [](MapChunk& c) { c.points_in_keyframe.resize(3, 0); }, MapRejection::kEmpty},
      {"nan", [nan](MapChunk& c) { c.points_in_keyframe(1, 2) = nan; },
       MapRejection::kNonFinitePoint},
      {"inf", [inf](MapChunk& c) { c.points_in_keyframe(0, 0) = inf; },
       MapRejection::kNonFinitePoint},
      {"far", [](MapChunk& c) { c.points_in_keyframe(0, 1) = 1e4f; }, MapRejection::kPointTooFar},
      {"voxel 0", [](MapChunk& c) { c.voxel_size_m = 0.0; }, MapRejection::kVoxelSizeOutOfRange},
      {"voxel nan", [nan](MapChunk& c) { c.voxel_size_m = nan; },
       MapRejection::kVoxelSizeOutOfRange},
      {"voxel 5", [](MapChunk& c) { c.voxel_size_m = 5.0; }, MapRejection::kVoxelSizeOutOfRange},
      {"too many",
       [](MapChunk& c) {
         c.points_in_keyframe.conservativeResize(3, 4);
         c.points_in_keyframe.col(3).setZero();
       },
       MapRejection::kTooManyPoints},
      {"rgb", [](MapChunk& c) { c.rgb.resize(3, 2); }, MapRejection::kRgbSizeMismatch},
      {"robot", [](MapChunk& c) { c.robot = 3; }, MapRejection::kRobotKeyMismatch},
  };
  for (const auto& c : cases) {
    MapChunk chunk = ValidChunk();
    c.spoil(chunk);
    MapRejection reason = MapRejection::kUnknownKeyframe;
    const Status status = ValidateMapChunk(chunk, limits, &reason);
    ASSERT_FALSE(status.ok()) << c.name;
    EXPECT_EQ(reason, c.reason) << c.name;
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_THAT(status.message(), StartsWith(std::string(MapRejectionName(c.reason)) + ":"))
        << c.name;
  }
}

TEST(ValidateMapChunk, APlainKeyMayBelongToAnyRobot) {
  MapChunk chunk = ValidChunk();
  chunk.keyframe = 42;
  EXPECT_TRUE(ValidateMapChunk(chunk, {}).ok());
}

TEST(RejectionCounts, CountsByReasonAndInTotal) {
  RejectionCounts counts;
  counts.Add(MapRejection::kDuplicateChunk);
  counts.Add(MapRejection::kDuplicateChunk);
  counts.Add(MapRejection::kInvalidPose);
  EXPECT_EQ(counts[MapRejection::kDuplicateChunk], 2);
  EXPECT_EQ(counts[MapRejection::kInvalidPose], 1);
  EXPECT_EQ(counts[MapRejection::kEmpty], 0);
  EXPECT_EQ(counts.total(), 3);
  EXPECT_STREQ(MapRejectionName(MapRejection::kUnknownKeyframe), "unknown_keyframe");
}

}  // namespace
}  // namespace cmap::map
