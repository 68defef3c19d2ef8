#include "evaluation/relative_pose_error.h"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic_trajectories.h"

namespace cmap {
namespace {

using ::cmap::testing::AxisRotation;
using ::cmap::testing::kDegToRad;

Pose3 At(double x) { return Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(x, 0, 0)); }

// Poses along x at `gt_x`, estimates at scale * gt_x, distance = gt_x.
struct LineCase {
  std::vector<Pose3> gt, est;
  std::vector<double> distance_m;
};
LineCase ScaledLine(const std::vector<double>& gt_x, double scale) {
  LineCase c;
  for (double x : gt_x) {
    c.gt.push_back(At(x));
    c.est.push_back(At(scale * x));
    c.distance_m.push_back(x);
  }
  return c;
}

TEST(RelativePoseErrors, IgnoresAGlobalOffsetOfTheEstimate) {
  std::vector<Pose3> gt, est;
  std::vector<double> distance_m;
  const Pose3 T_other_world(AxisRotation(1.0, {1, 2, 3}), Eigen::Vector3d(7, -3, 2));
  for (int i = 0; i < 30; ++i) {
    gt.push_back(Pose3(AxisRotation(0.1 * i, Eigen::Vector3d::UnitZ()), Eigen::Vector3d(i, 0, 0)));
    est.push_back(T_other_world * gt.back());
    distance_m.push_back(i);
  }
  const auto rpe = RelativePoseErrors(gt, est, distance_m, {1.0, 10.0});
  ASSERT_EQ(rpe.size(), 2u);
  EXPECT_EQ(rpe[0].pairs, 29);
  EXPECT_EQ(rpe[1].pairs, 20);
  for (const auto& s : rpe) {
    EXPECT_LT(s.translation_rmse_m, 1e-9);
    EXPECT_LT(s.rotation_rmse_deg, 1e-6);
  }
}

TEST(RelativePoseErrors, ScaleErrorGivesItsPercentage) {
  std::vector<double> x;
  for (int i = 0; i <= 20; ++i) x.push_back(i);
  const LineCase c = ScaledLine(x, 1.1);
  const auto rpe = RelativePoseErrors(c.gt, c.est, c.distance_m, {10.0});
  ASSERT_EQ(rpe.size(), 1u);
  EXPECT_EQ(rpe[0].length_m, 10.0);
  EXPECT_EQ(rpe[0].pairs, 11);  // starts 0..10 m of a 20 m path
  EXPECT_NEAR(rpe[0].translation_rmse_m, 1.0, 1e-9);
  EXPECT_NEAR(rpe[0].translation_mean_percent, 10.0, 1e-7);
  EXPECT_NEAR(rpe[0].rotation_rmse_deg, 0.0, 1e-9);
}

TEST(RelativePoseErrors, SegmentEndsAtTheFirstPoseAtLeastLengthAway) {
  // Uneven spacing; with est at 2x the segment error equals its true length:
  // pairs (0,2) 1.2 m, (1,3) 1.1 m, (2,4) 1.8 m, (3,4) 1.5 m.
  const LineCase c = ScaledLine({0.0, 0.4, 1.2, 1.5, 3.0}, 2.0);
  const auto rpe = RelativePoseErrors(c.gt, c.est, c.distance_m, {1.0});
  EXPECT_EQ(rpe[0].pairs, 4);
  const double expected = std::sqrt((1.2 * 1.2 + 1.1 * 1.1 + 1.8 * 1.8 + 1.5 * 1.5) / 4.0);
  EXPECT_NEAR(rpe[0].translation_rmse_m, expected, 1e-9);
  EXPECT_NEAR(rpe[0].translation_mean_percent, (1.2 + 1.1 + 1.8 + 1.5) / 4.0 * 100.0, 1e-7);
}

TEST(RelativePoseErrors, HeadingRateErrorAccumulatesPerSegment) {
  // The estimate turns 0.5 deg per metre too much: 5 deg over every 10 m.
  std::vector<Pose3> gt, est;
  std::vector<double> distance_m;
  for (int i = 0; i <= 30; ++i) {
    gt.push_back(At(i));
    est.push_back(Pose3(AxisRotation(0.5 * i * kDegToRad, Eigen::Vector3d::UnitZ()),
                        Eigen::Vector3d(i, 0, 0)));
    distance_m.push_back(i);
  }
  const auto rpe = RelativePoseErrors(gt, est, distance_m, {10.0});
  EXPECT_EQ(rpe[0].pairs, 21);
  EXPECT_NEAR(rpe[0].rotation_rmse_deg, 5.0, 1e-9);
}

TEST(RelativePoseErrors, SegmentLongerThanThePathHasNoPairs) {
  const LineCase c = ScaledLine({0.0, 1.0, 2.0}, 1.0);
  const auto rpe = RelativePoseErrors(c.gt, c.est, c.distance_m, {2.0, 2.5});
  EXPECT_EQ(rpe[0].pairs, 1);
  EXPECT_EQ(rpe[1].pairs, 0);
  EXPECT_TRUE(std::isnan(rpe[1].translation_rmse_m));
  EXPECT_TRUE(std::isnan(rpe[1].translation_mean_percent));
  EXPECT_TRUE(std::isnan(rpe[1].rotation_rmse_deg));
}

}  // namespace
}  // namespace cmap
