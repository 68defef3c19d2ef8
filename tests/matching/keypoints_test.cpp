#include "matching/keypoints.h"

#include <gtest/gtest.h>

#include "matching/preprocess.h"
#include "box_scene_surface.h"
#include "synthetic_clouds.h"

namespace cmap::matching {
namespace {

using testing::BoxSceneSurface;

KeypointOptions Options(KeypointDetector detector) {
  KeypointOptions options;
  options.detector = detector;
  options.harris_threshold = 1e-5;  // corners only: three normal orientations
  options.harris_radius_m = 0.4;
  options.iss_salient_radius_m = 0.4;
  options.iss_non_max_radius_m = 0.3;
  return options;
}

// Distance from p to the nearest box edge (where two faces meet).
bool NearAnEdgeOrCorner(const Eigen::Vector3f& p, const SurfaceCloud& surface, float radius) {
  // An edge point has neighbours whose normals span two or more directions.
  int x = 0, y = 0, z = 0;
  for (std::size_t i = 0; i < surface.size(); ++i) {
    if ((surface.points[i] - p).norm() > radius) continue;
    const Eigen::Vector3f n = surface.normals[i].cwiseAbs();
    x += n.x() > 0.9f;
    y += n.y() > 0.9f;
    z += n.z() > 0.9f;
  }
  return (x > 0) + (y > 0) + (z > 0) >= 2;
}

TEST(DetectKeypoints, HarrisFindsCornersOfTheBoxes) {
  const SurfaceCloud surface = BoxSceneSurface();
  const StatusOr<std::vector<int>> keypoints =
      DetectKeypoints(surface, Options(KeypointDetector::kHarris3d));
  ASSERT_TRUE(keypoints.ok()) << keypoints.status().ToString();
  ASSERT_GE(keypoints->size(), 8u);
  int on_edges = 0;
  for (int i : *keypoints) on_edges += NearAnEdgeOrCorner(surface.points[i], surface, 0.25f);
  EXPECT_GE(on_edges, static_cast<int>(0.9 * keypoints->size()));
}

TEST(DetectKeypoints, IssOptionFindsKeypointsToo) {
  const SurfaceCloud surface = BoxSceneSurface();
  const StatusOr<std::vector<int>> keypoints =
      DetectKeypoints(surface, Options(KeypointDetector::kIss3d));
  ASSERT_TRUE(keypoints.ok()) << keypoints.status().ToString();
  EXPECT_GE(keypoints->size(), 3u);
}

TEST(DetectKeypoints, CapsAtMaxKeypoints) {
  KeypointOptions options = Options(KeypointDetector::kHarris3d);
  options.max_keypoints = 5;
  const StatusOr<std::vector<int>> keypoints = DetectKeypoints(BoxSceneSurface(), options);
  ASSERT_TRUE(keypoints.ok());
  EXPECT_EQ(keypoints->size(), 5u);
}

TEST(DetectKeypoints, FlatGroundHasTooFewKeypoints) {
  SurfaceCloud plane;
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) {
      plane.points.push_back({0.1f * i, 0.1f * j, 0});
      plane.normals.push_back({0, 0, 1});
    }
  }
  const StatusOr<std::vector<int>> keypoints =
      DetectKeypoints(plane, Options(KeypointDetector::kHarris3d));
  ASSERT_FALSE(keypoints.ok());
  EXPECT_EQ(keypoints.status().code(), StatusCode::kFailedPrecondition);
}

TEST(DetectKeypoints, DegenerateInputsFailWithoutCrashing) {
  EXPECT_EQ(DetectKeypoints(SurfaceCloud{}, Options(KeypointDetector::kHarris3d)).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_FALSE(DetectKeypoints(SurfaceCloud{}, Options(KeypointDetector::kIss3d)).ok());
  SurfaceCloud mismatched;
  mismatched.points = {{0, 0, 0}};
  EXPECT_EQ(DetectKeypoints(mismatched, Options(KeypointDetector::kHarris3d)).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace cmap::matching
