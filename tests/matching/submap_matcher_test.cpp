#include "matching/submap_matcher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "geometry/so3.h"
#include "graph/information.h"
#include "lidar_pair.h"

namespace cmap::matching {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::unique_ptr<SubmapMatcher> MakeMatcher(std::uint32_t robot) {
  StatusOr<std::unique_ptr<SubmapMatcher>> matcher =
      SubmapMatcher::Create(MatchingOptions{}, robot);
  EXPECT_TRUE(matcher.ok());
  return std::move(*matcher);
}

TEST(SubmapMatcher, InvalidOptionsAreRefused) {
  MatchingOptions options;
  options.ransac.min_inliers = 1;
  const auto matcher = SubmapMatcher::Create(options, 0);
  ASSERT_FALSE(matcher.ok());
  EXPECT_NE(matcher.status().message().find("ransac.min_inliers"), std::string::npos);
}

TEST(SubmapMatcher, EmptyOrTinyScansFailAsValues) {
  const auto matcher = MakeMatcher(0);
  EXPECT_FALSE(matcher->ExtractFeatures(PointCloud{}).ok());
  PointCloud tiny;
  tiny.points = {{1, 0, 0}, {0, 1, 0}, {std::nanf(""), 0, 0}};
  EXPECT_FALSE(matcher->ExtractFeatures(tiny).ok());
}

TEST(SubmapMatcher, MatchAgainstAnEmptyStoreOrBadInputIsAFailureValue) {
  const testing::LidarPair* pair = testing::GetLidarPair();
  ASSERT_NE(pair, nullptr);
  const auto matcher = MakeMatcher(0);
  const StatusOr<ScanFeatures> scan = matcher->ExtractFeatures(pair->source);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  EXPECT_EQ(matcher->Match(*scan, Pose3::Identity()).termination,
            MatchTermination::kNoLandmarksInWindow);

  Pose3 nan_guess;
  nan_guess.translation.x() = std::nan("");
  EXPECT_EQ(matcher->Match(*scan, nan_guess).termination, MatchTermination::kInvalidInput);
  ScanFeatures broken = *scan;
  broken.features.descriptors.pop_back();
  EXPECT_EQ(matcher->Match(broken, Pose3::Identity()).termination, MatchTermination::kInvalidInput);
  EXPECT_FALSE(matcher->AddKeyframe(0, 0.0, Pose3::Identity(), broken).ok());
  EXPECT_EQ(matcher->Match(ScanFeatures{}, Pose3::Identity()).termination,
            MatchTermination::kInvalidInput);
}

// Own keyframe at a non-trivial ENU pose: ICP refinement, both frames of the result.
TEST(SubmapMatcher, MatchesTheRealLidarPairAgainstAnOwnKeyframe) {
  const testing::LidarPair* pair = testing::GetLidarPair();
  ASSERT_NE(pair, nullptr);
  const auto matcher = MakeMatcher(0);
  const Pose3 T_enu_keyframe(Eigen::Matrix3d(ExpSO3({0.0, 0.0, 1.2})), Eigen::Vector3d(40, -7, 2));
  const StatusOr<ScanFeatures> keyframe = matcher->ExtractFeatures(pair->target);
  ASSERT_TRUE(keyframe.ok()) << keyframe.status().ToString();
  const StatusOr<LandmarkSummary> summary = matcher->AddKeyframe(5, 1.0, T_enu_keyframe, *keyframe);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->keyframe_id, 5u);
  // Nearby keypoints with near-identical descriptors collapse into one landmark.
  EXPECT_LE(matcher->landmarks().size(), static_cast<int>(summary->num_keypoints()));
  EXPECT_GT(matcher->landmarks().size(), static_cast<int>(summary->num_keypoints()) / 2);

  const StatusOr<ScanFeatures> scan = matcher->ExtractFeatures(pair->source);
  ASSERT_TRUE(scan.ok());
  StageTimings timings;
  const MatchConstraint c = matcher->Match(*scan, T_enu_keyframe, &timings);
  ASSERT_TRUE(c.accepted()) << MatchTerminationName(c.termination) << ": " << c.message;
  EXPECT_EQ(c.refinement, Refinement::kIcpPointToPlane);
  EXPECT_EQ(c.matched_keyframe, (KeyframeId{0, 5}));
  EXPECT_LT(RotationAngle(c.T_keyframe_scan, pair->T_target_source), 2.0 * kDeg);
  EXPECT_LT(TranslationDistance(c.T_keyframe_scan, pair->T_target_source), 0.05);
  const Pose3 expected_enu = T_enu_keyframe * pair->T_target_source;
  EXPECT_LT(TranslationDistance(c.T_enu_scan, expected_enu), 0.05);
  EXPECT_TRUE(CheckInformation(c.information).ok());
  EXPECT_GE(c.num_ransac_inliers, MatchingOptions{}.ransac.min_inliers);
  EXPECT_GT(timings.icp_ms, 0.0);
  EXPECT_GT(timings.total_ms(), timings.icp_ms);

  // The same keyframe filtered out, or a window elsewhere: nothing to match.
  const KeyframeFilter not_five = [](const KeyframeId& k) { return k.keyframe_id != 5; };
  EXPECT_EQ(matcher->Match(*scan, T_enu_keyframe, nullptr, not_five).termination,
            MatchTermination::kNoLandmarksInWindow);
  const Pose3 far(Eigen::Quaterniond::Identity(), Eigen::Vector3d(5000, 0, 0));
  EXPECT_EQ(matcher->Match(*scan, far).termination, MatchTermination::kNoLandmarksInWindow);
}

// A match is a function of its inputs and the store: matches made before it
// (live, their number differs from run to run) do not change its RANSAC
// draws. Most of the keyframe's keypoints are moved off their places so that
// RANSAC has many outliers to get past and different draws end differently.
TEST(SubmapMatcher, AMatchDoesNotDependOnTheMatchesBeforeIt) {
  const testing::LidarPair* pair = testing::GetLidarPair();
  ASSERT_NE(pair, nullptr);
  const auto other = MakeMatcher(1);
  StatusOr<ScanFeatures> keyframe = other->ExtractFeatures(pair->target);
  ASSERT_TRUE(keyframe.ok());
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> offset(-1.5f, 1.5f);
  for (std::size_t k = 0; k < keyframe->features.keypoints.size(); ++k) {
    if (k % 5 < 3) keyframe->features.keypoints[k] += Eigen::Vector3f(offset(rng), offset(rng), offset(rng));
  }
  const StatusOr<LandmarkSummary> summary = other->AddKeyframe(3, 2.0, Pose3::Identity(), *keyframe);
  ASSERT_TRUE(summary.ok());
  const auto fresh = MakeMatcher(0);
  const auto used = MakeMatcher(0);
  ASSERT_TRUE(fresh->AddSummary(*summary).ok());
  ASSERT_TRUE(used->AddSummary(*summary).ok());
  const StatusOr<ScanFeatures> scan = fresh->ExtractFeatures(pair->source);
  ASSERT_TRUE(scan.ok());
  for (int i = 0; i < 5; ++i) {
    const Pose3 elsewhere(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.4 * i, 0.3, 0));
    EXPECT_GT(used->Match(*scan, elsewhere).num_correspondences, 0);
  }
  const MatchConstraint a = fresh->Match(*scan, Pose3::Identity());
  const MatchConstraint b = used->Match(*scan, Pose3::Identity());
  EXPECT_EQ(a.termination, b.termination);
  EXPECT_EQ(a.num_ransac_inliers, b.num_ransac_inliers);
  EXPECT_EQ(a.T_keyframe_scan_ransac.translation, b.T_keyframe_scan_ransac.translation);
}

// Another robot's keyframe arrives as a summary only: keypoints-only constraint.
TEST(SubmapMatcher, MatchesAgainstAnotherRobotsSummaryWithoutItsCloud) {
  const testing::LidarPair* pair = testing::GetLidarPair();
  ASSERT_NE(pair, nullptr);
  const auto other = MakeMatcher(1);
  const StatusOr<ScanFeatures> keyframe = other->ExtractFeatures(pair->target);
  ASSERT_TRUE(keyframe.ok());
  const StatusOr<LandmarkSummary> summary =
      other->AddKeyframe(3, 2.0, Pose3::Identity(), *keyframe);
  ASSERT_TRUE(summary.ok());

  const auto self = MakeMatcher(0);
  const StatusOr<InsertStats> inserted = self->AddSummary(*summary);
  ASSERT_TRUE(inserted.ok()) << inserted.status().ToString();
  EXPECT_EQ(inserted->added + inserted->merged, static_cast<int>(summary->num_keypoints()));
  EXPECT_EQ(self->landmarks().size(), other->landmarks().size());
  const StatusOr<ScanFeatures> scan = self->ExtractFeatures(pair->source);
  ASSERT_TRUE(scan.ok());
  const MatchConstraint c = self->Match(*scan, Pose3::Identity());
  ASSERT_TRUE(c.accepted()) << MatchTerminationName(c.termination) << ": " << c.message;
  EXPECT_EQ(c.refinement, Refinement::kKeypointsOnly);
  EXPECT_EQ(c.matched_keyframe, (KeyframeId{1, 3}));
  // Keypoints are voxel centroids: coarser than ICP, still a useful separator.
  EXPECT_LT(RotationAngle(c.T_keyframe_scan, pair->T_target_source), 3.0 * kDeg);
  EXPECT_LT(TranslationDistance(c.T_keyframe_scan, pair->T_target_source), 0.3);
  EXPECT_TRUE(CheckInformation(c.information).ok());

  LandmarkSummary corrupt = *summary;
  corrupt.descriptors.resize(7);
  EXPECT_FALSE(self->AddSummary(corrupt).ok());
}

}  // namespace
}  // namespace cmap::matching
