#include "report/robot_results.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace cmap::report {
namespace {

using ::testing::HasSubstr;

// A turning, climbing path sampled at 1 s; robot `id` starts elsewhere.
Trajectory GroundTruth(int id, int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double a = 0.1 * i;
    t.push_back({static_cast<double>(i),
                 Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(10.0 * id + 8.0 * std::cos(a), 8.0 * std::sin(a), 0.05 * i))});
  }
  return t;
}

// Odometry T_odom_body: ground truth seen from T_world_odom, plus a y error
// of drift_m_per_step * i in the world frame (so its ATE is known exactly).
RobotDataset Robot(int id, int n, const Pose3& T_world_odom, double drift_m_per_step) {
  RobotDataset r;
  r.name = "robot" + std::to_string(id);
  r.id = id;
  r.T_world_odom = T_world_odom;
  r.groundtruth = GroundTruth(id, n);
  for (const StampedPose& p : r.groundtruth) {
    Pose3 drifted = p.T_world_body;
    drifted.translation.y() += drift_m_per_step * p.stamp_s;
    r.odometry.push_back({p.stamp_s, T_world_odom.Inverse() * drifted});
  }
  return r;
}

// The estimate: exact ground truth at every second stamp, in a team frame
// T_team_world away from the world.
Trajectory EstimateInTeamFrame(const RobotDataset& r, const Pose3& T_team_world) {
  Trajectory est;
  for (std::size_t i = 0; i < r.groundtruth.size(); i += 2) {
    est.push_back({r.groundtruth[i].stamp_s, T_team_world * r.groundtruth[i].T_world_body});
  }
  return est;
}

const Pose3 kTeamWorld(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.1, 1.0).normalized())),
                       Eigen::Vector3d(3.0, -4.0, 1.0));

TEST(EvaluateRobots, AnExactTeamEstimateHasNoErrorAndOdometryKeepsItsKnownDrift) {
  const int n = 41;
  Dataset dataset;
  dataset.name = "synthetic";
  dataset.robots = {Robot(0, n, Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 0)), 0.01),
                    Robot(1, n, Pose3::Identity(), 0.02)};
  const std::vector<RobotRunSummary> runs = {{"robot0", 0, "a.tum", 2.0, true, 5, 1, 100},
                                             {"robot1", 1, "b.tum", 2.0, true, 5, 0, 200}};
  const std::vector<Trajectory> estimates = {EstimateInTeamFrame(dataset.robots[0], kTeamWorld),
                                             EstimateInTeamFrame(dataset.robots[1], kTeamWorld)};
  auto results = EvaluateRobots(dataset, runs, estimates);
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  ASSERT_EQ(results->size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const RobotResult& r = (*results)[k];
    const double drift = k == 0 ? 0.01 : 0.02;
    EXPECT_FALSE(r.own_alignment);
    EXPECT_EQ(r.estimate_errors.poses.size(), 21u);  // every second of 41 stamps
    EXPECT_NEAR(r.estimate_errors.ate_rmse_m, 0.0, 1e-6);
    EXPECT_NEAR(r.estimate_errors.rot_rmse_deg, 0.0, 1e-4);
    // Odometry at stamps 0, 2, ..., 40: y error drift * t, RMSE by hand.
    double sum_sq = 0.0;
    for (int t = 0; t < n; t += 2) sum_sq += std::pow(drift * t, 2);
    EXPECT_NEAR(r.odometry_errors.ate_rmse_m, std::sqrt(sum_sq / 21), 1e-9);
    EXPECT_NEAR(r.odometry_errors.mae_xyz_m.x(), 0.0, 1e-9);
    EXPECT_NEAR(r.odometry_errors.mae_xyz_m.y(), drift * 20.0, 1e-9);  // mean of drift * t
    // The estimate in the world lies on ground truth; odometry is drawn from the true start.
    EXPECT_NEAR((r.estimate_in_world.back().T_world_body.translation -
                 r.groundtruth.back().T_world_body.translation).norm(), 0.0, 1e-6);
    EXPECT_NEAR((r.odometry_in_world.front().T_world_body.translation -
                 r.groundtruth.front().T_world_body.translation).norm(), 0.0, 1e-9);
    EXPECT_EQ(r.odometry_in_world.size(), static_cast<std::size_t>(n));
  }
}

TEST(EvaluateRobots, ARobotOutsideTheTeamIsAlignedOnItsOwn) {
  Dataset dataset;
  dataset.robots = {Robot(0, 21, Pose3::Identity(), 0.0), Robot(1, 21, Pose3::Identity(), 0.0)};
  const Pose3 other_frame(Eigen::Quaterniond(Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(50, 0, 0));
  const std::vector<RobotRunSummary> runs = {{"robot0", 0, "a.tum", 2.0, true, 1, 0, std::nullopt},
                                             {"robot1", 1, "b.tum", 2.0, false, 0, 0, std::nullopt}};
  auto results = EvaluateRobots(dataset, runs,
                                {EstimateInTeamFrame(dataset.robots[0], kTeamWorld),
                                 EstimateInTeamFrame(dataset.robots[1], other_frame)});
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  EXPECT_FALSE((*results)[0].own_alignment);
  EXPECT_TRUE((*results)[1].own_alignment);
  EXPECT_NEAR((*results)[1].estimate_errors.ate_rmse_m, 0.0, 1e-6);
  EXPECT_NEAR((*results)[0].estimate_errors.ate_rmse_m, 0.0, 1e-6);
}

TEST(EvaluateRobots, FailsNamingARobotTheDatasetDoesNotHave) {
  Dataset dataset;
  dataset.name = "synthetic";
  dataset.robots = {Robot(0, 11, Pose3::Identity(), 0.0)};
  auto results = EvaluateRobots(dataset, {{"ghost", 7, "g.tum", 1.0, false, 0, 0, std::nullopt}},
                                {EstimateInTeamFrame(dataset.robots[0], kTeamWorld)});
  ASSERT_FALSE(results.ok());
  EXPECT_THAT(results.status().message(), HasSubstr("ghost"));
}

TEST(EvaluateRobots, FailsWhenNoEstimateStampMatchesGroundTruth) {
  Dataset dataset;
  dataset.robots = {Robot(0, 11, Pose3::Identity(), 0.0)};
  Trajectory shifted = EstimateInTeamFrame(dataset.robots[0], kTeamWorld);
  for (auto& p : shifted) p.stamp_s += 0.5;  // between ground-truth samples
  auto results = EvaluateRobots(dataset, {{"robot0", 0, "a.tum", 2.0, true, 1, 0, std::nullopt}}, {shifted});
  EXPECT_FALSE(results.ok());
}

// Ground truth at 50 Hz, an estimate at stamps between its samples (a
// real recording's keyframes): read by interpolation, still exact.
TEST(EvaluateRobots, GroundTruthIsReadBetweenItsSamples) {
  Dataset d;
  d.name = "between";
  RobotDataset r = Robot(0, 40, Pose3(), 0.0);
  for (StampedPose& p : r.groundtruth) p.stamp_s *= 0.02;  // 50 Hz, within kEvaluationMaxGap_s
  for (StampedPose& p : r.odometry) p.stamp_s *= 0.02;
  Trajectory estimate;
  for (std::size_t i = 0; i + 1 < r.groundtruth.size(); i += 3) {
    const StampedPose& a = r.groundtruth[i];
    const StampedPose& b = r.groundtruth[i + 1];
    const Pose3 mid = a.T_world_body * ExpSE3(0.5 * LogSE3(a.T_world_body.Inverse() * b.T_world_body));
    estimate.push_back({0.5 * (a.stamp_s + b.stamp_s), kTeamWorld * mid});
  }
  d.robots = {r};
  RobotRunSummary run{r.name, r.id, "", 1.0, true, 1, 0, std::nullopt};
  auto results = EvaluateRobots(d, {run}, {estimate});
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  EXPECT_LT((*results)[0].estimate_errors.ate_rmse_m, 1e-9);
  EXPECT_EQ((*results)[0].estimate_errors.poses.size(), estimate.size());
}

TEST(EvaluateRobots, WithoutGroundTruthNothingIsScored) {
  Dataset d;
  d.name = "no truth";
  RobotDataset r = Robot(0, 20, Pose3(), 0.0);
  const Trajectory estimate = EstimateInTeamFrame(r, kTeamWorld);
  r.groundtruth.clear();
  r.T_world_odom.reset();
  d.robots = {r};
  RobotRunSummary run{r.name, r.id, "", 1.0, true, 1, 0, std::nullopt};
  auto results = EvaluateRobots(d, {run}, {estimate});
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  EXPECT_FALSE((*results)[0].scored);
  EXPECT_EQ((*results)[0].estimate_in_world.size(), estimate.size());
}

}  // namespace
}  // namespace cmap::report
