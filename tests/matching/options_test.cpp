#include "matching/options.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cmap::matching {
namespace {

TEST(MatchingOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(MatchingOptions{}.IsValid(&why)) << why;
  EXPECT_TRUE(MatchingOptions{}.IsValid(nullptr));
}

TEST(MatchingOptions, InvalidFieldIsNamedWithItsValue) {
  MatchingOptions options;
  options.preprocess.voxel_size_m = -0.1;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "preprocess.voxel_size_m must be > 0, got -0.1");

  options = MatchingOptions{};
  options.ransac.confidence = 1.5;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("ransac.confidence"), std::string::npos) << why;

  options = MatchingOptions{};
  options.icp.final_correspondence_distance_m = 5.0;  // above the starting distance
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("final_correspondence_distance_m"), std::string::npos) << why;
}

TEST(MatchingOptions, RadiiBelowTheVoxelSizeAreRejected) {
  MatchingOptions options;
  options.preprocess.normal_radius_m = 0.5 * options.preprocess.voxel_size_m;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("normal_radius_m"), std::string::npos) << why;
}

TEST(MatchingOptions, NotANumberIsRejected) {
  MatchingOptions options;
  options.constraint.max_fitness_rmse_m = std::nan("");
  EXPECT_FALSE(options.IsValid(nullptr));
}

TEST(MatchingOptions, ScaleLengthsScalesLengthsOnly) {
  const MatchingOptions base;
  const MatchingOptions scaled = ScaleLengths(base, 0.01);
  EXPECT_DOUBLE_EQ(scaled.preprocess.voxel_size_m, 0.01 * base.preprocess.voxel_size_m);
  EXPECT_DOUBLE_EQ(scaled.descriptors.fpfh_radius_m, 0.01 * base.descriptors.fpfh_radius_m);
  EXPECT_DOUBLE_EQ(scaled.icp.cauchy_scale_m, 0.01 * base.icp.cauchy_scale_m);
  EXPECT_DOUBLE_EQ(scaled.ransac.edge_length_tolerance, base.ransac.edge_length_tolerance);
  EXPECT_EQ(scaled.keypoints.max_keypoints, base.keypoints.max_keypoints);
  EXPECT_DOUBLE_EQ(scaled.icp.convergence_rotation_rad, base.icp.convergence_rotation_rad);
  EXPECT_TRUE(scaled.IsValid(nullptr));
}

}  // namespace
}  // namespace cmap::matching
