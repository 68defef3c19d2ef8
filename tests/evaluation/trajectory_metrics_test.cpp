#include "evaluation/trajectory_metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "synthetic_trajectories.h"

namespace cmap {
namespace {

using ::cmap::testing::AxisRotation;
using ::cmap::testing::Corkscrew;
using ::cmap::testing::kDegToRad;
using ::cmap::testing::MakeTrajectory;
using ::cmap::testing::StraightLine;
using ::testing::HasSubstr;

// Every pose of `t` moved by `offset` in the world frame.
Trajectory Shifted(Trajectory t, const Eigen::Vector3d& offset) {
  for (auto& p : t) p.T_world_body.translation += offset;
  return t;
}

// Every pose of `t` rotated by `q` in its own body frame.
Trajectory RotatedInBody(Trajectory t, const Eigen::Quaterniond& q) {
  for (auto& p : t) p.T_world_body.rotation = p.T_world_body.rotation * q;
  return t;
}

EvaluationOptions WithAlignment(AlignmentMode mode) {
  EvaluationOptions options;
  options.alignment = mode;
  return options;
}

void ExpectVectorNear(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, double tol) {
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(actual[a], expected[a], tol) << "axis " << a;
}

TEST(EvaluateTrajectory, ConstantOffsetIsTheAteUnlessAligned) {
  const Trajectory gt = StraightLine(11);
  const Trajectory est = Shifted(gt, {0, 1, 0});
  const auto none = EvaluateTrajectory(gt, est, WithAlignment(AlignmentMode::kNone));
  ASSERT_TRUE(none.ok()) << none.status().ToString();
  EXPECT_EQ(none->poses.size(), 11u);
  EXPECT_NEAR(none->ate_rmse_m, 1.0, 1e-12);
  ExpectVectorNear(none->mae_xyz_m, {0, 1, 0}, 1e-12);
  ExpectVectorNear(none->mse_xyz_m2, {0, 1, 0}, 1e-12);
  EXPECT_NEAR(none->rot_rmse_deg, 0.0, 1e-9);
  EXPECT_NEAR(none->distance_m, 10.0, 1e-12);
  EXPECT_NEAR(none->drift_percent, 10.0, 1e-10);

  const auto se3 = EvaluateTrajectory(gt, est, WithAlignment(AlignmentMode::kSE3));
  ASSERT_TRUE(se3.ok()) << se3.status().ToString();
  EXPECT_NEAR(se3->ate_rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(se3->T_gtworld_estworld.translation.y(), -1.0, 1e-9);
}

TEST(EvaluateTrajectory, PerAxisErrorsAverageAbsoluteValues) {
  // Offsets alternate +-2 m in x and are 0 or 3 m in z: MAE (2, 0, 1.5),
  // MSE (4, 0, 4.5), ATE sqrt(mean(4 + z^2)) = sqrt(8.5).
  const Trajectory gt = StraightLine(4);
  Trajectory est = gt;
  const std::vector<Eigen::Vector3d> offsets = {{2, 0, 0}, {-2, 0, 3}, {2, 0, 0}, {-2, 0, 3}};
  for (int i = 0; i < 4; ++i) est[i].T_world_body.translation += offsets[i];
  const auto e = EvaluateTrajectory(gt, est, {});
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  ExpectVectorNear(e->mae_xyz_m, {2, 0, 1.5}, 1e-12);
  ExpectVectorNear(e->mse_xyz_m2, {4, 0, 4.5}, 1e-12);
  EXPECT_NEAR(e->ate_rmse_m, std::sqrt(8.5), 1e-12);
  EXPECT_NEAR(e->final_error_m, std::sqrt(13.0), 1e-12);
}

TEST(EvaluateTrajectory, BodyFrameYawOffsetIsTheRotationError) {
  // On a path that rolls and turns, a yaw offset in the body frame must show
  // as pure yaw, which it would not if R_err were taken in the world frame.
  const Trajectory gt = Corkscrew(40);
  const Trajectory est = RotatedInBody(gt, AxisRotation(5 * kDegToRad, Eigen::Vector3d::UnitZ()));
  const auto e = EvaluateTrajectory(gt, est, {});
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  EXPECT_NEAR(e->rot_rmse_deg, 5.0, 1e-9);
  ExpectVectorNear(e->mae_rpy_deg, {0, 0, 5}, 1e-9);
  ExpectVectorNear(e->mse_rpy_deg2, {0, 0, 25}, 1e-7);
  EXPECT_NEAR(e->ate_rmse_m, 0.0, 1e-12);
}

TEST(EvaluateTrajectory, RollAndPitchOffsetsLandOnTheirAxes) {
  const Trajectory gt = Corkscrew(20);
  const auto roll = EvaluateTrajectory(
      gt, RotatedInBody(gt, AxisRotation(-3 * kDegToRad, Eigen::Vector3d::UnitX())), {});
  ASSERT_TRUE(roll.ok());
  ExpectVectorNear(roll->mae_rpy_deg, {3, 0, 0}, 1e-9);
  EXPECT_NEAR(roll->poses[7].rpy_error_deg.x(), -3.0, 1e-9);
  const auto pitch = EvaluateTrajectory(
      gt, RotatedInBody(gt, AxisRotation(4 * kDegToRad, Eigen::Vector3d::UnitY())), {});
  ASSERT_TRUE(pitch.ok());
  ExpectVectorNear(pitch->mae_rpy_deg, {0, 4, 0}, 1e-9);
}

TEST(EvaluateTrajectory, YawErrorIsWrappedToPlusMinus180) {
  const Trajectory gt = StraightLine(5);
  const auto e = EvaluateTrajectory(
      gt, RotatedInBody(gt, AxisRotation(190 * kDegToRad, Eigen::Vector3d::UnitZ())), {});
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->poses[0].rpy_error_deg.z(), -170.0, 1e-9);
  EXPECT_NEAR(e->mae_rpy_deg.z(), 170.0, 1e-9);
  EXPECT_NEAR(e->rot_rmse_deg, 170.0, 1e-9);
}

TEST(EvaluateTrajectory, DriftIsFinalErrorOverDistance) {
  // 100 m line, the estimate 2 % long: 2 m final error, 2 % drift.
  const Trajectory gt = StraightLine(101);
  Trajectory est = gt;
  for (auto& p : est) p.T_world_body.translation.x() *= 1.02;
  const auto e = EvaluateTrajectory(gt, est, {});
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->distance_m, 100.0, 1e-9);
  EXPECT_NEAR(e->final_error_m, 2.0, 1e-9);
  EXPECT_NEAR(e->drift_percent, 2.0, 1e-9);
  EXPECT_NEAR(e->poses[50].distance_m, 50.0, 1e-9);
}

TEST(EvaluateTrajectory, DistanceFollowsEveryGroundTruthPose) {
  // Three sides of a 10 m square sampled every metre, estimated only at both
  // ends and halfway: the distance is the full 30 m, not the 22.4 m of chords.
  const Trajectory gt = MakeTrajectory(31, [](int i) {
    const Eigen::Vector3d p = i <= 10   ? Eigen::Vector3d(i, 0, 0)
                              : i <= 20 ? Eigen::Vector3d(10, i - 10, 0)
                                        : Eigen::Vector3d(30 - i, 10, 0);
    return Pose3(Eigen::Quaterniond::Identity(), p);
  });
  const Trajectory est = {gt[0], gt[15], gt[30]};
  const auto e = EvaluateTrajectory(gt, est, {});
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->distance_m, 30.0, 1e-12);
  EXPECT_NEAR(e->poses[1].distance_m, 15.0, 1e-12);
  const auto part = EvaluateTrajectory(gt, {gt[5], gt[25]}, {});
  ASSERT_TRUE(part.ok());
  EXPECT_NEAR(part->distance_m, 20.0, 1e-12);  // from the first matched pose on
}

TEST(EvaluateTrajectory, Se3AlignmentUndoesARigidWorldOffset) {
  const Trajectory gt = Corkscrew(50);
  const Pose3 T_gtworld_estworld(AxisRotation(0.7, {0.1, 0.2, 1.0}), Eigen::Vector3d(3, -2, 1));
  Trajectory est = gt;
  for (auto& p : est) p.T_world_body = T_gtworld_estworld.Inverse() * p.T_world_body;

  const auto aligned = EvaluateTrajectory(gt, est, WithAlignment(AlignmentMode::kSE3));
  ASSERT_TRUE(aligned.ok()) << aligned.status().ToString();
  EXPECT_NEAR(aligned->ate_rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(aligned->rot_rmse_deg, 0.0, 1e-6);
  EXPECT_LT(RotationAngle(aligned->T_gtworld_estworld, T_gtworld_estworld), 1e-9);

  const auto raw = EvaluateTrajectory(gt, est, {});
  ASSERT_TRUE(raw.ok());
  EXPECT_GT(raw->ate_rmse_m, 1.0);
  EXPECT_NEAR(raw->rot_rmse_deg, 0.7 / kDegToRad, 1e-6);
  // RPE is relative, so the world offset is invisible to it either way.
  EXPECT_NEAR(raw->rpe[0].translation_rmse_m, aligned->rpe[0].translation_rmse_m, 1e-9);
}

TEST(EvaluateTrajectory, RpeUsesTheConfiguredLengths) {
  EvaluationOptions options;
  options.rpe_segment_lengths_m = {5.0, 1000.0};
  const auto e = EvaluateTrajectory(StraightLine(21), StraightLine(21), options);
  ASSERT_TRUE(e.ok());
  ASSERT_EQ(e->rpe.size(), 2u);
  EXPECT_EQ(e->rpe[0].pairs, 16);
  EXPECT_EQ(e->rpe[1].pairs, 0);
}

TEST(EvaluateTrajectory, StationaryGroundTruthHasNoDriftPercentage) {
  const Trajectory gt = MakeTrajectory(5, [](int) { return Pose3::Identity(); });
  const auto e = EvaluateTrajectory(gt, Shifted(gt, {0, 0, 1}), {});
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->distance_m, 0.0);
  EXPECT_TRUE(std::isnan(e->drift_percent));
}

TEST(EvaluateTrajectory, ReportsEveryFailure) {
  const Trajectory gt = StraightLine(5);
  EXPECT_THAT(EvaluateTrajectory({}, gt, {}).status().message(), HasSubstr("empty"));
  EXPECT_THAT(EvaluateTrajectory(gt, {}, {}).status().message(), HasSubstr("empty"));
  Trajectory late = gt;
  for (auto& p : late) p.stamp_s += 50.0;
  EXPECT_THAT(EvaluateTrajectory(gt, late, {}).status().message(),
              HasSubstr("no estimate stamp lies within 0.01 s"));
  const auto one = EvaluateTrajectory(gt, {gt[2]}, WithAlignment(AlignmentMode::kSE3));
  EXPECT_EQ(one.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_TRUE(EvaluateTrajectory(gt, {gt[2]}, {}).ok());  // align none needs only one

  EvaluationOptions bad;
  bad.max_time_diff_s = -1.0;
  EXPECT_THAT(EvaluateTrajectory(gt, gt, bad).status().message(), HasSubstr("max_time_diff_s"));
  bad = {};
  bad.rpe_segment_lengths_m = {10.0, 0.0};
  EXPECT_THAT(EvaluateTrajectory(gt, gt, bad).status().message(),
              HasSubstr("rpe_segment_lengths_m"));
}

TEST(RollPitchYaw, InvertsTheZyxComposition) {
  for (const Eigen::Vector3d& rpy : {Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(-3.0, 1.2, 2.9),
                                    Eigen::Vector3d(0, 0, -3.1)}) {
    const Eigen::Matrix3d R = (AxisRotation(rpy.z(), Eigen::Vector3d::UnitZ()) *
                               AxisRotation(rpy.y(), Eigen::Vector3d::UnitY()) *
                               AxisRotation(rpy.x(), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    ExpectVectorNear(RollPitchYaw(R), rpy, 1e-12);
  }
}

TEST(CumulativeDistances, SumsStepLengths) {
  const Trajectory t = MakeTrajectory(3, [](int i) {
    return Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(3.0 * i, 4.0 * i * i, 0));
  });
  const std::vector<double> d = CumulativeDistances(t);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0], 0.0);
  EXPECT_NEAR(d[1], 5.0, 1e-12);                            // (3, 4)
  EXPECT_NEAR(d[2], 5.0 + std::sqrt(9.0 + 144.0), 1e-12);  // (3, 12)
  EXPECT_TRUE(CumulativeDistances({}).empty());
}

TEST(ErrorsToCsv, OneRowPerMatchedPose) {
  const Trajectory gt = MakeTrajectory(
      2, [](int i) { return Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, 0, 0)); },
      0.5, 10.0);
  Trajectory est = Shifted(gt, {0, 3, 4});
  est[1].T_world_body.rotation = AxisRotation(90 * kDegToRad, Eigen::Vector3d::UnitZ());
  const auto e = EvaluateTrajectory(gt, est, {});
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(ErrorsToCsv(*e),
            "stamp_s,distance_m,error_m,error_x_m,error_y_m,error_z_m,"
            "rotation_error_deg,roll_error_deg,pitch_error_deg,yaw_error_deg\n"
            "10.000000000,0,5,0,3,4,0,0,0,0\n"
            "10.500000000,1,5,0,3,4,90,0,0,90\n");
}

}  // namespace
}  // namespace cmap
