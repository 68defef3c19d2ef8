#include "simulation/odometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cmap::sim {
namespace {

// A straight drive along a heading of 0.7 rad at 1 m/s, 10 Hz, on flat ground.
Trajectory Straight(double length_m) {
  Trajectory t;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  for (int k = 0; k <= int(length_m * 10); ++k)
    t.push_back(
        {0.1 * k, Pose3(q, Eigen::Vector3d(3, 4, 1) + 0.1 * k * (q * Eigen::Vector3d::UnitX()))});
  return t;
}

// A circle of radius 20 m: heading changes, so scale and yaw errors interact.
Trajectory Circle() {
  Trajectory t;
  for (int k = 0; k <= 1257; ++k) {
    const double a = 0.1 * k / 20.0;
    t.push_back({0.1 * k, Pose3(Eigen::Quaterniond(
                                    Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ())),
                                Eigen::Vector3d(20 * std::cos(a), 20 * std::sin(a), 0))});
  }
  return t;
}

OdometryNoiseOptions Noiseless() {
  OdometryNoiseOptions n;
  n.scale_error = n.yaw_bias_rad_per_m = n.yaw_noise_rad_per_sqrt_m = 0;
  n.translation_noise_m_per_sqrt_m = n.tilt_noise_rad = 0;
  return n;
}

TEST(SimulateOdometry, NoiselessOdometryIsGroundTruthInTheOdomFrame) {
  const Trajectory gt = Circle();
  Rng rng(1);
  const OdometryResult odom = SimulateOdometry(gt, Noiseless(), rng);
  EXPECT_NEAR(YawOf(odom.T_world_odom.rotation), M_PI / 2, 1e-9);
  for (size_t k = 0; k < gt.size(); k += 50) {
    const Pose3 estimate = odom.T_world_odom * odom.odometry[k].T_world_body;
    EXPECT_LT(TranslationDistance(estimate, gt[k].T_world_body), 1e-9);
    EXPECT_LT(RotationAngle(estimate, gt[k].T_world_body), 1e-9);
  }
}

TEST(SimulateOdometry, ScaleErrorStretchesDistances) {
  OdometryNoiseOptions n = Noiseless();
  n.scale_error = 0.03;
  const Trajectory gt = Circle();
  Rng rng(1);
  const OdometryResult odom = SimulateOdometry(gt, n, rng);
  EXPECT_NEAR(PathLength(odom.odometry), 1.03 * PathLength(gt), 1e-6);
  // On a straight line every segment's chord is its length: drift is the scale error.
  const Trajectory line = Straight(200);
  const OdometryResult straight = SimulateOdometry(line, n, rng);
  EXPECT_NEAR(RelativeDriftPercent(line, straight.odometry, {50, 100}), 3.0, 0.01);
}

TEST(SimulateOdometry, YawBiasAccumulatesPerMetre) {
  OdometryNoiseOptions n = Noiseless();
  n.yaw_bias_rad_per_m = 0.001;
  const Trajectory gt = Straight(100);
  Rng rng(1);
  const OdometryResult odom = SimulateOdometry(gt, n, rng);
  EXPECT_NEAR(YawOf(odom.odometry.back().T_world_body.rotation), 0.001 * 100, 1e-9);
  // Lateral error of an arc with curvature b over L: about b L^2 / 2.
  EXPECT_NEAR(odom.odometry.back().T_world_body.translation.y(), 0.001 * 100 * 100 / 2, 0.1);
}

// Over many runs, random-walk noise grows with sqrt(distance) at the configured rate.
TEST(SimulateOdometry, WhiteNoiseStatisticsMatchTheConfiguration) {
  OdometryNoiseOptions n = Noiseless();
  n.translation_noise_m_per_sqrt_m = 0.02;
  n.yaw_noise_rad_per_sqrt_m = 0.002;
  n.tilt_noise_rad = 0.003;
  const double length = 50;
  const Trajectory gt = Straight(length);
  double along = 0, yaw = 0, roll = 0;
  const int runs = 400;
  for (int run = 0; run < runs; ++run) {
    Rng rng(DeriveSeed(5, {uint64_t(run)}));
    const OdometryResult odom = SimulateOdometry(gt, n, rng);
    const Pose3& end = odom.odometry.back().T_world_body;
    along += std::pow(end.translation.x() - length, 2) / runs;
    yaw += std::pow(YawOf(end.rotation), 2) / runs;
    const Eigen::Matrix3d R = end.R();
    roll += std::pow(std::atan2(R(2, 1), R(2, 2)), 2) / runs;
  }
  // 400 samples estimate a standard deviation to ~3.5 %; allow 4 sigma.
  EXPECT_NEAR(std::sqrt(along), 0.02 * std::sqrt(length), 0.14 * 0.02 * std::sqrt(length));
  EXPECT_NEAR(std::sqrt(yaw), 0.002 * std::sqrt(length), 0.14 * 0.002 * std::sqrt(length));
  EXPECT_NEAR(std::sqrt(roll), 0.003, 0.14 * 0.003);  // tilt error stays bounded
}

TEST(RelativeDriftPercent, NeedsSegmentsThatFit) {
  const Trajectory gt = Straight(30);
  EXPECT_TRUE(std::isnan(RelativeDriftPercent(gt, gt, {50})));
  EXPECT_NEAR(RelativeDriftPercent(gt, gt, {10, 20}), 0.0, 1e-9);
}

}  // namespace
}  // namespace cmap::sim
