#include "evaluation/alignment.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "synthetic_trajectories.h"

namespace cmap {
namespace {

using ::cmap::testing::AxisRotation;
using ::cmap::testing::kDegToRad;

std::vector<Eigen::Vector3d> SpreadPoints() {
  return {{0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {1, 5, 2}, {-2, 1, 1}, {0, -3, 4}};
}

TEST(AlignSE3, RecoversAKnownRigidTransform) {
  const Pose3 T_gtworld_estworld(
      AxisRotation(30 * kDegToRad, {0.2, -0.3, 1.0}), Eigen::Vector3d(10.0, -4.0, 2.5));
  const std::vector<Eigen::Vector3d> p_est = SpreadPoints();
  std::vector<Eigen::Vector3d> p_gt;
  for (const auto& p : p_est) p_gt.push_back(T_gtworld_estworld * p);
  const auto T = AlignSE3(p_gt, p_est);
  ASSERT_TRUE(T.ok()) << T.status().ToString();
  EXPECT_LT(TranslationDistance(*T, T_gtworld_estworld), 1e-9);
  EXPECT_LT(RotationAngle(*T, T_gtworld_estworld), 1e-9);
}

TEST(AlignSE3, DoesNotFitScale) {
  // Centred points scaled by 2: the best rigid fit is the identity, leaving
  // the scale error in place (a Sim(3) fit would remove it).
  std::vector<Eigen::Vector3d> p_est = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
  std::vector<Eigen::Vector3d> p_gt;
  for (const auto& p : p_est) p_gt.push_back(2.0 * p);
  const auto T = AlignSE3(p_gt, p_est);
  ASSERT_TRUE(T.ok()) << T.status().ToString();
  EXPECT_LT(T->translation.norm(), 1e-12);
  EXPECT_LT(RotationAngle(*T, Pose3::Identity()), 1e-9);
}

TEST(AlignSE3, RejectsUnpairedOrTooFewPoints) {
  const auto mismatched = AlignSE3(SpreadPoints(), {{0, 0, 0}});
  EXPECT_EQ(mismatched.status().code(), StatusCode::kInvalidArgument);
  const auto one = AlignSE3({{1, 2, 3}}, {{0, 0, 0}});
  EXPECT_EQ(one.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(one.status().message(), ::testing::HasSubstr("at least 2 matched poses, got 1"));
}

TEST(TransformTrajectory, PremultipliesEveryPoseAndKeepsStamps) {
  const Pose3 T(AxisRotation(90 * kDegToRad, Eigen::Vector3d::UnitZ()), Eigen::Vector3d(1, 0, 0));
  const Trajectory in = cmap::testing::StraightLine(3);
  const Trajectory out = TransformTrajectory(T, in);
  ASSERT_EQ(out.size(), 3u);
  // (2, 0, 0) rotated to (0, 2, 0), then shifted by (1, 0, 0).
  EXPECT_LT((out[2].T_world_body.translation - Eigen::Vector3d(1, 2, 0)).norm(), 1e-12);
  EXPECT_NEAR(RotationAngle(out[2].T_world_body, T), 0.0, 1e-12);
  EXPECT_EQ(out[2].stamp_s, in[2].stamp_s);
}

TEST(AlignmentMode, ParsesItsOwnNames) {
  for (AlignmentMode mode : {AlignmentMode::kNone, AlignmentMode::kSE3}) {
    const auto parsed = ParseAlignmentMode(AlignmentModeName(mode));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, mode);
  }
  const auto bad = ParseAlignmentMode("sim3");
  EXPECT_THAT(bad.status().message(), ::testing::HasSubstr("expected none or se3"));
}

}  // namespace
}  // namespace cmap
