#include "matching/descriptors.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "matching/preprocess.h"
#include "box_scene_surface.h"
#include "synthetic_clouds.h"

namespace cmap::matching {
namespace {

using testing::BoxSceneSurface;

DescriptorOptions Options() {
  DescriptorOptions options;
  options.fpfh_radius_m = 0.6;
  options.shot_radius_m = 0.6;
  return options;
}

void ExpectUnitRows(const FeatureSet& features) {
  for (std::size_t i = 0; i < features.size(); ++i) {
    double norm2 = 0.0;
    for (int k = 0; k < features.dimension(); ++k) norm2 += std::pow(features.descriptor(i)[k], 2);
    EXPECT_NEAR(norm2, 1.0, 1e-5);
  }
}

TEST(ComputeDescriptors, FpfhRowsAreUnitNormAndRotationInvariant) {
  const SurfaceCloud surface = BoxSceneSurface();
  const std::vector<int> indices = {10, 500, 1500, 2500};
  const StatusOr<FeatureSet> features = ComputeDescriptors(surface, indices, Options());
  ASSERT_TRUE(features.ok()) << features.status().ToString();
  EXPECT_EQ(features->kind, DescriptorKind::kFpfh33);
  ASSERT_EQ(features->size(), indices.size());
  ExpectUnitRows(*features);

  const Eigen::Matrix3f R = Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized()).matrix();
  SurfaceCloud rotated = surface;
  for (auto& p : rotated.points) p = R * p + Eigen::Vector3f(5, -3, 1);
  for (auto& n : rotated.normals) n = R * n;
  const StatusOr<FeatureSet> again = ComputeDescriptors(rotated, indices, Options());
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->size(), indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i) {
    for (int k = 0; k < 33; ++k) {
      EXPECT_NEAR(features->descriptor(i)[k], again->descriptor(i)[k], 1e-3) << i << " " << k;
    }
  }
}

TEST(ComputeDescriptors, ColourCloudsGetColourShot) {
  SurfaceCloud surface = BoxSceneSurface();
  for (std::size_t i = 0; i < surface.size(); ++i) {
    const auto shade = static_cast<std::uint8_t>(40 + (i * 37) % 200);
    surface.colors.push_back({shade, static_cast<std::uint8_t>(255 - shade), 128});
  }
  const StatusOr<FeatureSet> features = ComputeDescriptors(surface, {100, 900, 1700}, Options());
  ASSERT_TRUE(features.ok()) << features.status().ToString();
  EXPECT_EQ(features->kind, DescriptorKind::kShotColor1344);
  EXPECT_EQ(features->dimension(), 1344);
  EXPECT_EQ(features->descriptors.size(), features->size() * 1344);
  EXPECT_GE(features->size(), 1u);
  ExpectUnitRows(*features);
}

TEST(ComputeDescriptors, IsolatedKeypointIsDroppedNotReturnedAsZero) {
  SurfaceCloud surface = BoxSceneSurface();
  surface.points.push_back({100, 100, 100});
  surface.normals.push_back({0, 0, 1});
  const int isolated = static_cast<int>(surface.size()) - 1;
  const StatusOr<FeatureSet> features = ComputeDescriptors(surface, {10, isolated}, Options());
  ASSERT_TRUE(features.ok());
  ASSERT_EQ(features->size(), 1u);
  EXPECT_EQ(features->keypoints[0], surface.points[10]);
}

TEST(ComputeDescriptors, DegenerateInputs) {
  const SurfaceCloud surface = BoxSceneSurface();
  const StatusOr<FeatureSet> none = ComputeDescriptors(surface, {}, Options());
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->size(), 0u);
  EXPECT_EQ(ComputeDescriptors(surface, {-1}, Options()).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      ComputeDescriptors(surface, {static_cast<int>(surface.size())}, Options()).status().code(),
      StatusCode::kInvalidArgument);
  EXPECT_FALSE(ComputeDescriptors(SurfaceCloud{}, {0}, Options()).ok());
}

}  // namespace
}  // namespace cmap::matching
