#include "evaluation/team_accuracy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "synthetic_trajectories.h"

namespace cmap {
namespace {

using ::cmap::testing::AxisRotation;
using ::cmap::testing::Corkscrew;
using ::cmap::testing::kDegToRad;
using ::cmap::testing::MakeTrajectory;

// Keyframe period of every test: key index k is stamp k * kPeriod_s, so the
// synthetic trajectories are sampled at that period from 0.
constexpr double kPeriod_s = 0.5;
// Aligned figures are exact up to the SVD's rounding.
constexpr double kTolerance = 1e-9;

KeyStamps Grid(const std::map<Key, Pose3>& estimate) { return GridStamps(estimate, kPeriod_s); }

Trajectory OnKeyStamps(const Trajectory& t) {
  return MakeTrajectory(
      static_cast<int>(t.size()), [&](int i) { return t[i].T_world_body; }, kPeriod_s, 0.0);
}

// n poses 1 m apart along x at height z_m, no rotation.
Trajectory Line(int n, double z_m = 0.0) {
  return MakeTrajectory(
      n, [z_m](int i) { return Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, 0, z_m)); },
      kPeriod_s, 0.0);
}

// The same corkscrew as the metric tests, on key stamps, moved by `offset`.
Trajectory Helix(int n, const Eigen::Vector3d& offset) {
  Trajectory t = OnKeyStamps(Corkscrew(n));
  for (auto& p : t) p.T_world_body.translation += offset;
  return t;
}

// Every pose of `t` premultiplied by T_a_world.
Trajectory Moved(const Pose3& T_a_world, Trajectory t) {
  for (auto& p : t) p.T_world_body = T_a_world * p.T_world_body;
  return t;
}

// A robot whose odometry, put in the world by its (non-identity) true
// T_world_odom, is `odometry_in_world`.
RobotDataset MakeRobot(int id, const Trajectory& groundtruth, const Trajectory& odometry_in_world) {
  RobotDataset r;
  r.name = "r" + std::to_string(id);
  r.id = id;
  r.T_world_odom = Pose3(AxisRotation(0.7, Eigen::Vector3d::UnitZ()), Eigen::Vector3d(3, -2, 1));
  r.groundtruth = groundtruth;
  r.odometry = Moved(r.T_world_odom->Inverse(), odometry_in_world);
  return r;
}

// Exact odometry: ate_odometry_m 0 up to rounding.
RobotDataset MakeRobot(int id, const Trajectory& groundtruth) {
  return MakeRobot(id, groundtruth, groundtruth);
}

// `trajectory` as a team estimate of robot `robot`, keyed by index.
void AddEstimate(RobotId robot, const Trajectory& trajectory, std::map<Key, Pose3>* estimate) {
  for (std::size_t k = 0; k < trajectory.size(); ++k)
    (*estimate)[MakeKey(robot, k)] = trajectory[k].T_world_body;
}

// Every robot's ground truth moved by T_team_world, as its estimate.
std::map<Key, Pose3> TeamEstimate(const Dataset& dataset, const Pose3& T_team_world) {
  std::map<Key, Pose3> estimate;
  for (const RobotDataset& r : dataset.robots)
    AddEstimate(r.id, Moved(T_team_world, r.groundtruth), &estimate);
  return estimate;
}

Dataset TwoHelices() {
  Dataset d;
  d.name = "two_helices";
  d.robots = {MakeRobot(0, Helix(30, Eigen::Vector3d::Zero())),
              MakeRobot(1, Helix(25, Eigen::Vector3d(20, 5, -1)))};
  return d;
}

void ExpectPoseNear(const Pose3& actual, const Pose3& expected) {
  EXPECT_NEAR(TranslationDistance(actual, expected), 0.0, 1e-9);
  EXPECT_NEAR(RotationAngle(actual, expected), 0.0, 1e-9);
}

TEST(EvaluateTeam, AnOffsetOfTheWholeTeamIsAlignedAway) {
  const Dataset d = TwoHelices();
  const Pose3 T_team_world(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-40, 12, 3));
  auto accuracy = EvaluateTeam(d, TeamEstimate(d, T_team_world), Grid(TeamEstimate(d, T_team_world)));
  ASSERT_TRUE(accuracy.ok()) << accuracy.status().ToString();
  ExpectPoseNear(accuracy->T_world_team, T_team_world.Inverse());
  ASSERT_EQ(accuracy->robots.size(), 2u);
  for (const RobotAccuracy& r : accuracy->robots) {
    ASSERT_TRUE(r.ate_m.has_value()) << r.name;
    EXPECT_NEAR(*r.ate_m, 0.0, kTolerance) << r.name;
    EXPECT_EQ(r.poses, r.robot == 0 ? 30 : 25);
  }
}

TEST(EvaluateTeam, ARotationOfTheWholeTeamIsAlignedAway) {
  const Dataset d = TwoHelices();
  const Pose3 T_team_world(AxisRotation(40 * kDegToRad, Eigen::Vector3d(1, 2, 3)),
                           Eigen::Vector3d(5, -7, 2));
  auto accuracy = EvaluateTeam(d, TeamEstimate(d, T_team_world), Grid(TeamEstimate(d, T_team_world)));
  ASSERT_TRUE(accuracy.ok()) << accuracy.status().ToString();
  ExpectPoseNear(accuracy->T_world_team, T_team_world.Inverse());
  for (const RobotAccuracy& r : accuracy->robots) {
    ASSERT_TRUE(r.ate_m.has_value()) << r.name;
    EXPECT_NEAR(*r.ate_m, 0.0, kTolerance) << r.name;
  }
}

// Robot 2 has no separator, so its estimate is in a frame of its own.
class ARobotInAFrameOfItsOwn : public ::testing::Test {
 protected:
  void SetUp() override {
    d_ = TwoHelices();
    d_.robots.push_back(MakeRobot(2, Helix(20, Eigen::Vector3d(-10, 30, 0))));
    estimate_ = TeamEstimate(d_, Pose3::Identity());
    const Pose3 T_own_world(AxisRotation(90 * kDegToRad, Eigen::Vector3d::UnitZ()),
                            Eigen::Vector3d(100, 0, 0));
    AddEstimate(2, Moved(T_own_world, d_.robots[2].groundtruth), &estimate_);
  }
  Dataset d_;
  std::map<Key, Pose3> estimate_;
};

TEST_F(ARobotInAFrameOfItsOwn, HasNoAteOutsideAlignOnAndDoesNotSpoilTheOthers) {
  auto accuracy = EvaluateTeam(d_, estimate_, Grid(estimate_), {0, 1});
  ASSERT_TRUE(accuracy.ok()) << accuracy.status().ToString();
  ASSERT_EQ(accuracy->robots.size(), 3u);
  const RobotAccuracy& outside = accuracy->robots[2];
  EXPECT_EQ(outside.robot, 2);
  EXPECT_FALSE(outside.ate_m.has_value());
  EXPECT_FALSE(outside.ate_ratio.has_value());
  EXPECT_FALSE(outside.ate_ratio_aligned.has_value());
  EXPECT_EQ(outside.poses, 20);  // its odometry is still evaluated
  EXPECT_TRUE(outside.ate_odometry_aligned_m.has_value());
  for (int i : {0, 1}) {
    ASSERT_TRUE(accuracy->robots[i].ate_m.has_value());
    EXPECT_NEAR(*accuracy->robots[i].ate_m, 0.0, kTolerance) << accuracy->robots[i].name;
  }
}

TEST_F(ARobotInAFrameOfItsOwn, SpoilsEveryonesAteWhenAligned) {
  auto accuracy = EvaluateTeam(d_, estimate_, Grid(estimate_));
  ASSERT_TRUE(accuracy.ok()) << accuracy.status().ToString();
  ASSERT_TRUE(accuracy->robots[0].ate_m.has_value());
  EXPECT_GT(*accuracy->robots[0].ate_m, 1.0);
}

// Heights h, -h, -h, h, ... for a line along x: zero mean and uncorrelated
// with x in every block of four, so no rigid motion reduces them and the
// team alignment stays the identity.
Trajectory Perturbed(Trajectory line, double h_m) {
  constexpr double kSigns[4] = {1, -1, -1, 1};
  for (std::size_t k = 0; k < line.size(); ++k)
    line[k].T_world_body.translation.z() += kSigns[k % 4] * h_m;
  return line;
}

TEST(EvaluateTeam, AnErrorNoRigidMotionRemovesIsItsRms) {
  constexpr double kH_m = 0.3;
  Dataset d;
  d.robots = {MakeRobot(0, Line(12)), MakeRobot(1, Helix(30, Eigen::Vector3d(0, 8, 0)))};
  std::map<Key, Pose3> estimate;
  AddEstimate(0, Perturbed(d.robots[0].groundtruth, kH_m), &estimate);
  AddEstimate(1, d.robots[1].groundtruth, &estimate);
  auto accuracy = EvaluateTeam(d, estimate, Grid(estimate));
  ASSERT_TRUE(accuracy.ok()) << accuracy.status().ToString();
  ExpectPoseNear(accuracy->T_world_team, Pose3::Identity());
  ASSERT_TRUE(accuracy->robots[0].ate_m && accuracy->robots[1].ate_m);
  EXPECT_NEAR(*accuracy->robots[0].ate_m, kH_m, kTolerance);
  EXPECT_NEAR(*accuracy->robots[1].ate_m, 0.0, kTolerance);
}

// sqrt(mean k^2) and sqrt(mean (k - mean k)^2) over k = 0..n-1.
double RmsIndex(int n) { return std::sqrt((n - 1.0) * (2.0 * n - 1.0) / 6.0); }
double StdIndex(int n) { return std::sqrt((n * n - 1.0) / 12.0); }

// A wheel-scale error along a straight line: odometry puts pose k at
// (1 + s) k instead of k. From the true start the error is s k (RMS
// s sqrt(mean k^2)); the best rigid alignment can only centre it,
// s (k - mean k) (RMS s * std k), since no rotation shortens a line.
TEST(EvaluateTeam, AlignedOdometryKeepsScaleDriftButNotItsOffset) {
  constexpr int kN = 12;
  constexpr double kScale = 0.1, kH_m = 0.3;
  const Trajectory line = Line(kN, 2.0);
  Trajectory odometry = line;
  for (auto& p : odometry) p.T_world_body.translation.x() *= 1.0 + kScale;
  Dataset d;
  d.robots = {MakeRobot(0, line, odometry), MakeRobot(1, Helix(30, Eigen::Vector3d(0, 8, 0)))};
  std::map<Key, Pose3> estimate;
  AddEstimate(0, Perturbed(line, kH_m), &estimate);
  AddEstimate(1, d.robots[1].groundtruth, &estimate);
  auto accuracy = EvaluateTeam(d, estimate, Grid(estimate));
  ASSERT_TRUE(accuracy.ok()) << accuracy.status().ToString();
  const RobotAccuracy& r = accuracy->robots[0];
  const double unaligned_m = kScale * RmsIndex(kN), aligned_m = kScale * StdIndex(kN);
  EXPECT_NEAR(r.ate_odometry_m, unaligned_m, kTolerance);
  ASSERT_TRUE(r.ate_odometry_aligned_m.has_value());
  EXPECT_NEAR(*r.ate_odometry_aligned_m, aligned_m, kTolerance);
  ASSERT_TRUE(r.ate_ratio && r.ate_ratio_aligned);
  EXPECT_NEAR(*r.ate_ratio, kH_m / unaligned_m, kTolerance);
  EXPECT_NEAR(*r.ate_ratio_aligned, kH_m / aligned_m, kTolerance);
}

// A heading error at the start, T_world_odom off by theta about z: a rigid
// error, all of it aligned away, while from the true start pose k is
// 2 sin(theta / 2) k off.
TEST(EvaluateTeam, AlignedOdometryRemovesAHeadingError) {
  constexpr int kN = 10;
  constexpr double kTheta = 5 * kDegToRad;
  const Trajectory line = Line(kN);
  const Pose3 T_turn(AxisRotation(kTheta, Eigen::Vector3d::UnitZ()), Eigen::Vector3d::Zero());
  Dataset d;
  d.robots = {MakeRobot(0, line, Moved(T_turn, line))};
  auto accuracy = EvaluateTeam(d, TeamEstimate(d, Pose3::Identity()), Grid(TeamEstimate(d, Pose3::Identity())));
  ASSERT_TRUE(accuracy.ok()) << accuracy.status().ToString();
  const RobotAccuracy& r = accuracy->robots[0];
  EXPECT_NEAR(r.ate_odometry_m, 2.0 * std::sin(kTheta / 2) * RmsIndex(kN), kTolerance);
  ASSERT_TRUE(r.ate_odometry_aligned_m.has_value());
  EXPECT_NEAR(*r.ate_odometry_aligned_m, 0.0, kTolerance);
  ASSERT_TRUE(r.ate_m.has_value());
  EXPECT_NEAR(*r.ate_m, 0.0, kTolerance);
}

TEST(EvaluateTeam, GivesNoRatioAgainstExactOdometry) {
  Dataset d;
  d.robots = {MakeRobot(0, Helix(30, Eigen::Vector3d::Zero()))};
  auto accuracy = EvaluateTeam(d, TeamEstimate(d, Pose3::Identity()), Grid(TeamEstimate(d, Pose3::Identity())));
  ASSERT_TRUE(accuracy.ok()) << accuracy.status().ToString();
  const RobotAccuracy& r = accuracy->robots[0];
  EXPECT_NEAR(r.ate_odometry_m, 0.0, kTolerance);
  ASSERT_TRUE(r.ate_m.has_value());
  EXPECT_FALSE(r.ate_ratio.has_value());
  EXPECT_FALSE(r.ate_ratio_aligned.has_value()) << *r.ate_odometry_aligned_m;
}

TEST(EvaluateTeam, FailsWithFewerThanThreeMatchedPoses) {
  Dataset d;
  d.robots = {MakeRobot(0, Line(2))};
  auto accuracy = EvaluateTeam(d, TeamEstimate(d, Pose3::Identity()), Grid(TeamEstimate(d, Pose3::Identity())));
  EXPECT_FALSE(accuracy.ok());
  EXPECT_THAT(accuracy.status().message(), ::testing::HasSubstr("only 2 estimate poses"));
}

}  // namespace
}  // namespace cmap
