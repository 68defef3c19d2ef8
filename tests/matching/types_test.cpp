#include "matching/types.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cmap::matching {
namespace {

LandmarkSummary ValidSummary() {
  FeatureSet features;
  features.kind = DescriptorKind::kFpfh33;
  features.keypoints = {{1, 2, 3}, {4, 5, 6}};
  features.descriptors.assign(2 * 33, 0.1f);
  return MakeLandmarkSummary(3, 17, 12.5, Pose3::Identity(), features);
}

TEST(LandmarkSummary, MakePacksKeypointsAndDescriptors) {
  const LandmarkSummary s = ValidSummary();
  EXPECT_EQ(s.robot_id, 3u);
  EXPECT_EQ(s.keyframe_id, 17u);
  EXPECT_EQ(s.num_keypoints(), 2u);
  EXPECT_EQ(s.keypoints_xyz, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(s.payload_bytes(), (6 + 66) * sizeof(float));
  EXPECT_TRUE(ValidateSummary(s).ok());
}

TEST(LandmarkSummary, ValidationNamesEachDefect) {
  LandmarkSummary s = ValidSummary();
  s.descriptor_kind = static_cast<DescriptorKind>(9);
  EXPECT_NE(ValidateSummary(s).message().find("unknown descriptor kind 9"), std::string::npos);

  s = ValidSummary();
  s.keypoints_xyz.pop_back();
  EXPECT_NE(ValidateSummary(s).message().find("multiple of 3"), std::string::npos);

  s = ValidSummary();
  s.descriptors.pop_back();
  EXPECT_NE(ValidateSummary(s).message().find("expected 66"), std::string::npos);

  s = ValidSummary();
  s.descriptors[5] = std::nanf("");
  EXPECT_NE(ValidateSummary(s).message().find("non-finite"), std::string::npos);

  s = ValidSummary();
  s.T_enu_keyframe.rotation.coeffs() << 0, 0, 0, 2;  // not unit
  EXPECT_NE(ValidateSummary(s).message().find("invalid keyframe pose"), std::string::npos);
}

TEST(DescriptorKind, DimensionsAndNames) {
  EXPECT_EQ(DescriptorDimension(DescriptorKind::kFpfh33), 33);
  EXPECT_EQ(DescriptorDimension(DescriptorKind::kShotColor1344), 1344);
  EXPECT_EQ(DescriptorDimension(static_cast<DescriptorKind>(0)), 0);
  EXPECT_STREQ(DescriptorKindName(DescriptorKind::kShotColor1344), "shot_color1344");
}

}  // namespace
}  // namespace cmap::matching
