#include "matching/preprocess.h"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic_clouds.h"

namespace cmap::matching {
namespace {

PreprocessOptions Options() {
  PreprocessOptions options;
  options.min_range_m = 0.0;
  options.max_range_m = 100.0;
  options.voxel_size_m = 0.2;
  options.normal_radius_m = 0.5;
  return options;
}

TEST(FilterAndDownsample, EmptyCloudFailsWithoutCrashing) {
  const StatusOr<PointCloud> out = FilterAndDownsample(PointCloud{}, Options());
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kFailedPrecondition);
}

TEST(FilterAndDownsample, DropsNonFiniteAndOutOfRangePoints) {
  PointCloud cloud;
  testing::AddGridPatch({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 0.05f, &cloud);
  const std::size_t grid_points = cloud.size();
  cloud.points.push_back({std::nanf(""), 0, 0});
  cloud.points.push_back({500, 0, 0});  // beyond max_range_m
  PreprocessOptions options = Options();
  options.voxel_size_m = 0.01;  // below the spacing: every finite point in range is kept
  const StatusOr<PointCloud> out = FilterAndDownsample(cloud, options);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->size(), grid_points);
  for (const Eigen::Vector3f& p : out->points) EXPECT_TRUE(p.allFinite());
}

TEST(FilterAndDownsample, KeepsOneCentroidPerVoxel) {
  PointCloud cloud;
  testing::AddGridPatch({0.01f, 0.01f, 0.01f}, {1.98f, 0, 0}, {0, 1.98f, 0}, 0.02f, &cloud);
  PreprocessOptions options = Options();
  options.voxel_size_m = 0.5;
  options.min_points = 10;
  const StatusOr<PointCloud> out = FilterAndDownsample(cloud, options);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->size(), 16u);  // a 2 m x 2 m patch in 0.5 m voxels
  options.min_points = 17;
  EXPECT_EQ(FilterAndDownsample(cloud, options).status().code(), StatusCode::kFailedPrecondition);
}

TEST(FilterAndDownsample, ColoursMustMatchPoints) {
  PointCloud cloud = testing::MakeBoxScene(0.2f);
  cloud.colors.resize(3);
  EXPECT_EQ(FilterAndDownsample(cloud, Options()).status().code(), StatusCode::kInvalidArgument);
}

TEST(FilterAndDownsample, VoxelIndexOverflowIsAnErrorNotASilentNoOp) {
  PointCloud cloud;
  testing::AddGridPatch({0, 0, 0}, {90, 0, 0}, {0, 90, 0}, 1.0f, &cloud);
  testing::AddGridPatch({0, 0, 0}, {90, 0, 0}, {0, 0, 90}, 1.0f, &cloud);
  PreprocessOptions options = Options();
  options.max_range_m = 1000.0;
  options.voxel_size_m = 0.001;  // (90 m / 1 mm)^3 voxels overflow a 32-bit index
  options.normal_radius_m = 0.01;
  const StatusOr<PointCloud> out = FilterAndDownsample(cloud, options);
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.status().message().find("too small"), std::string::npos);
}

TEST(EstimateNormals, PlaneNormalsPointTowardsTheSensor) {
  PointCloud cloud;
  testing::AddGridPatch({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, 0.1f, &cloud);
  cloud.sensor_origin = {0, 0, 2};
  const StatusOr<SurfaceCloud> surface = EstimateNormals(cloud, Options());
  ASSERT_TRUE(surface.ok()) << surface.status().ToString();
  ASSERT_EQ(surface->size(), cloud.size());
  for (const Eigen::Vector3f& n : surface->normals) {
    EXPECT_NEAR(n.z(), 1.0f, 1e-4f);
    EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
  }
  cloud.sensor_origin = {0, 0, -2};
  const StatusOr<SurfaceCloud> below = EstimateNormals(cloud, Options());
  ASSERT_TRUE(below.ok());
  EXPECT_NEAR(below->normals.front().z(), -1.0f, 1e-4f);
}

TEST(EstimateNormals, DropsLinesAndIsolatedPoints) {
  PointCloud cloud;
  testing::AddGridPatch({-2, -2, 0}, {4, 0, 0}, {0, 4, 0}, 0.1f, &cloud);
  const std::size_t plane = cloud.size();
  for (int i = 0; i < 50; ++i) cloud.points.push_back({10.0f + 0.05f * i, 0, 0});  // a line
  cloud.points.push_back({-20, -20, 0});                                           // isolated
  const StatusOr<SurfaceCloud> surface = EstimateNormals(cloud, Options());
  ASSERT_TRUE(surface.ok()) << surface.status().ToString();
  EXPECT_EQ(surface->size(), plane);
}

TEST(EstimateNormals, TooFewPointsFail) {
  PointCloud cloud;
  cloud.points = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}};
  EXPECT_EQ(EstimateNormals(cloud, Options()).status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace cmap::matching
