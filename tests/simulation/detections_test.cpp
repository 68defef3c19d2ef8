#include "simulation/detections.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cmap::sim {
namespace {

Scene Flat(std::vector<Solid> solids = {}) {
  return Scene(Heightfield::Flat(-100, -100, 0.5f, 400, 400, 0.2f), std::move(solids));
}

// A robot standing still at (x, y) with heading yaw for 20 s at 10 Hz.
Trajectory Parked(double x, double y, double yaw) {
  Trajectory t;
  for (int k = 0; k <= 200; ++k)
    t.push_back(
        {0.1 * k, Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                        Eigen::Vector3d(x, y, 0.4))});
  return t;
}

DetectorOptions Camera() {
  DetectorOptions d;
  d.max_range_m = 20;
  d.horizontal_fov_deg = 90;
  d.vertical_fov_deg = 60;
  return d;
}

std::vector<RobotDetection> Detect(const Scene& scene, const Trajectory& a, const Trajectory& b,
                                   const DetectorOptions& d) {
  const Pose3 mount(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.6));
  const std::vector<DetectableRobot> robots = {{"a", &a, mount, d}, {"b", &b, mount, d}};
  Rng rng(7);
  return SimulateDetections(scene, robots[0], robots, rng);
}

TEST(SimulateDetections, OnlyWhenInRangeAndInView) {
  const Scene scene = Flat();
  const Trajectory observer = Parked(0, 0, 0);
  EXPECT_EQ(Detect(scene, observer, Parked(10, 2, 1.0), Camera()).size(), 21u);  // 1 Hz over 20 s
  EXPECT_TRUE(Detect(scene, observer, Parked(25, 0, 0), Camera()).empty());      // too far
  EXPECT_TRUE(Detect(scene, observer, Parked(-10, 0, 0), Camera()).empty());     // behind
  EXPECT_TRUE(Detect(scene, observer, Parked(5, 6, 0), Camera()).empty());       // 50 deg left
  DetectorOptions all_round = Camera();
  all_round.horizontal_fov_deg = 360;
  EXPECT_EQ(Detect(scene, observer, Parked(-10, 0, 0), all_round).size(), 21u);
  DetectorOptions off = Camera();
  off.enabled = false;
  EXPECT_TRUE(Detect(scene, observer, Parked(10, 2, 1.0), off).empty());
}

TEST(SimulateDetections, NotWhenOccluded) {
  Solid boulder;
  boulder.center_m = {5, 0, 0.5f};
  boulder.half_extent_m = {1.0f, 1.0f, 1.5f};
  const Scene scene = Flat({boulder});
  const Trajectory observer = Parked(0, 0, 0);
  EXPECT_TRUE(Detect(scene, observer, Parked(10, 0, 0), Camera()).empty());
  EXPECT_EQ(Detect(scene, observer, Parked(10, 5, 0), Camera()).size(), 21u);  // beside it
}

// T_meas = T_true * Exp(xi): the logged errors must have the reported covariance.
TEST(SimulateDetections, NoiseMatchesTheReportedCovariance) {
  const Scene scene = Flat();
  DetectorOptions d = Camera();
  d.rate_hz = 10;
  d.translation_noise_m = 0.05;
  d.translation_noise_per_m = 0.01;
  d.rotation_noise_rad = 0.03;
  const Trajectory a = Parked(0, 0, 0), b = Parked(10, 0, 0.5);
  const auto detections = Detect(scene, a, b, d);
  ASSERT_EQ(detections.size(), 201u);
  const Pose3 truth = a[0].T_world_body.Inverse() * b[0].T_world_body;
  Matrix6d sample = Matrix6d::Zero();
  for (const auto& det : detections) {
    const Vector6d xi = LogSE3(truth.Inverse() * det.T_observer_target);
    sample += xi * xi.transpose() / double(detections.size());
  }
  const Matrix6d& reported = detections[0].covariance;
  const double range = (Eigen::Vector3d(10, 0, 0.3) - Eigen::Vector3d(0, 0, 0.6)).norm();
  EXPECT_NEAR(reported(0, 0), std::pow(0.05 + 0.01 * range, 2), 1e-12);
  EXPECT_NEAR(reported(3, 3), 0.03 * 0.03, 1e-12);
  for (int k = 0; k < 6; ++k) {
    // 201 samples: a variance is estimated to ~10 %; allow 4 sigma.
    EXPECT_NEAR(sample(k, k), reported(k, k), 0.4 * reported(k, k)) << "axis " << k;
  }
  EXPECT_EQ(detections[0].observer, "a");
  EXPECT_EQ(detections[0].target, "b");
}

// Asked-for false detections: only between robots far apart at that stamp,
// in view and in range as a true one would be, one per stamp and target,
// with the covariance of a true detection at their range.
TEST(SimulateFalseDetections, PlausibleButNeverWhereTheRobotsWere) {
  const Pose3 mount(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.6));
  const Trajectory observer = Parked(0, 0, 0), far = Parked(100, 0, 0), near = Parked(10, 0, 0);
  const DetectorOptions d = Camera();
  const std::vector<DetectableRobot> apart = {{"a", &observer, mount, d}, {"b", &far, mount, d}};
  Rng rng(3);
  const auto out = SimulateFalseDetections(apart[0], apart, 10, rng);
  ASSERT_EQ(out.size(), 10u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const RobotDetection& x = out[i];
    EXPECT_EQ(x.target, "b");
    EXPECT_EQ(x.observer, "a");
    const Eigen::Vector3d centre = x.T_observer_target * Eigen::Vector3d(0, 0, d.target_height_m);
    EXPECT_TRUE(InFieldOfView(d, mount.translation, centre)) << centre.transpose();
    const double range = (centre - mount.translation).norm();
    const double s_t = d.translation_noise_m + d.translation_noise_per_m * range;
    EXPECT_NEAR(x.covariance(0, 0), s_t * s_t, 1e-12);
    if (i > 0) EXPECT_LT(out[i - 1].stamp_s, x.stamp_s) << "two at one stamp";
  }
  const std::vector<DetectableRobot> close = {{"a", &observer, mount, d}, {"b", &near, mount, d}};
  EXPECT_TRUE(SimulateFalseDetections(close[0], close, 10, rng).empty());
}

TEST(InFieldOfView, ChecksRangeAzimuthAndElevation) {
  const DetectorOptions d = Camera();
  const Eigen::Vector3d sensor(0, 0, 1);
  EXPECT_TRUE(InFieldOfView(d, sensor, {10, 9.9, 1}));    // 44.7 deg
  EXPECT_FALSE(InFieldOfView(d, sensor, {10, 10.1, 1}));  // 45.3 deg
  EXPECT_FALSE(InFieldOfView(d, sensor, {5, 0, 10}));     // 61 deg up
  EXPECT_FALSE(InFieldOfView(d, sensor, {20.1, 0, 1}));
}

}  // namespace
}  // namespace cmap::sim
