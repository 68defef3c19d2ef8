#include "evaluation/team_accuracy.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "evaluation/alignment.h"
#include "evaluation/trajectory_metrics.h"
#include "io/trajectory_interpolation.h"

namespace cmap {
namespace {

// Ground truth is resampled at the estimate's stamps, so a pair is matched
// exactly; 1 ms only absorbs float rounding.
constexpr double kStampTolerance_s = 1e-3;

// One robot's estimate as a trajectory, with ground truth and dead reckoning
// read at the same stamps: entry i of the three is one instant.
struct RobotPart {
  const RobotDataset* data = nullptr;
  Trajectory estimate, groundtruth, dead_reckoning;
  bool in_team = false;  // in `align_on`: aligned with the team and given an ATE
};

// Matched positions of every robot in the team alignment, in pair order.
struct AlignmentPairs {
  std::vector<Eigen::Vector3d> p_gt, p_est;
};

bool InTeam(const std::set<RobotId>& align_on, RobotId robot) {
  return align_on.empty() || align_on.count(robot) > 0;
}

// The estimate split by robot, in stamp order; poses without a stamp are left out.
std::map<RobotId, Trajectory> SplitByRobot(const std::map<Key, Pose3>& estimate, const KeyStamps& stamps) {
  std::map<RobotId, Trajectory> by_robot;
  for (const auto& [key, T_team_body] : estimate) {
    const auto robot = KeyRobot(key);
    const auto stamp = stamps.find(key);
    if (robot && stamp != stamps.end()) by_robot[*robot].push_back({stamp->second, T_team_body});
  }
  for (auto& [robot, t] : by_robot) {
    std::sort(t.begin(), t.end(), [](const StampedPose& a, const StampedPose& b) { return a.stamp_s < b.stamp_s; });
  }
  return by_robot;
}

// `estimate` cut to the stamps where ground truth and odometry can both be
// read, with those read beside it.
RobotPart Resample(const RobotDataset& data, const Trajectory& estimate, const Pose3& T_world_odom) {
  RobotPart part;
  part.data = &data;
  for (const StampedPose& e : estimate) {
    auto gt = PoseAt(data.groundtruth, e.stamp_s, kEvaluationMaxGap_s);
    auto odom = PoseAt(data.odometry, e.stamp_s, kEvaluationMaxGap_s);
    if (!gt.ok() || !odom.ok()) continue;
    part.estimate.push_back(e);
    part.groundtruth.push_back({e.stamp_s, *gt});
    part.dead_reckoning.push_back({e.stamp_s, T_world_odom * *odom});
  }
  return part;
}

// The robots with estimate poses where they have ground truth, in dataset
// order; the team's pairs are appended to `pairs`.
std::vector<RobotPart> MatchRobots(const Dataset& dataset, std::map<RobotId, Trajectory> by_robot,
                                   const std::set<RobotId>& align_on, AlignmentPairs* pairs) {
  std::vector<RobotPart> parts;
  for (const RobotDataset& data : dataset.robots) {
    const auto it = by_robot.find(data.id);
    const std::optional<Pose3> T_world_odom = WorldFromOdometry(data);
    if (it == by_robot.end() || !T_world_odom) continue;
    RobotPart part = Resample(data, it->second, *T_world_odom);
    if (part.estimate.empty()) continue;
    part.in_team = InTeam(align_on, data.id);
    if (part.in_team) {
      for (std::size_t i = 0; i < part.estimate.size(); ++i) {
        pairs->p_gt.push_back(part.groundtruth[i].T_world_body.translation);
        pairs->p_est.push_back(part.estimate[i].T_world_body.translation);
      }
    }
    parts.push_back(std::move(part));
  }
  return parts;
}

// Below this an odometry error is rounding (exact odometry, or an alignment
// of identical trajectories): a ratio against it would be noise.
constexpr double kNoError_m = 1e-9;

std::optional<double> Ratio(const std::optional<double>& ate_m,
                            const std::optional<double>& odometry_m) {
  if (!ate_m || !odometry_m || *odometry_m < kNoError_m) return std::nullopt;
  return *ate_m / *odometry_m;
}

// Step 3 for one robot: odometry unaligned and self-aligned, and the estimate
// under the team's alignment.
StatusOr<RobotAccuracy> EvaluateRobot(const RobotPart& part, const Pose3& T_world_team) {
  const RobotDataset& data = *part.data;
  EvaluationOptions options;  // no alignment of its own: the team's is applied
  options.max_time_diff_s = kStampTolerance_s;
  auto odometry = EvaluateTrajectory(part.groundtruth, part.dead_reckoning, options);
  if (!odometry.ok()) return odometry.status();
  RobotAccuracy a;
  a.name = data.name;
  a.robot = data.id;
  a.poses = static_cast<int>(part.estimate.size());
  a.distance_m = odometry->distance_m;
  a.ate_odometry_m = odometry->ate_rmse_m;
  a.drift_odometry_percent = odometry->distance_m > 0 ? odometry->drift_percent : 0.0;
  EvaluationOptions self_aligned = options;
  self_aligned.alignment = AlignmentMode::kSE3;
  // Fails only below 2 poses, where no alignment exists: the figure is absent.
  if (auto aligned = EvaluateTrajectory(part.groundtruth, part.dead_reckoning, self_aligned);
      aligned.ok()) {
    a.ate_odometry_aligned_m = aligned->ate_rmse_m;
  }
  if (part.in_team) {
    auto team = EvaluateTrajectory(part.groundtruth, TransformTrajectory(T_world_team, part.estimate), options);
    if (!team.ok()) return team.status();
    a.ate_m = team->ate_rmse_m;
  }
  a.ate_ratio = Ratio(a.ate_m, a.ate_odometry_m);
  a.ate_ratio_aligned = Ratio(a.ate_m, a.ate_odometry_aligned_m);
  return a;
}

}  // namespace

int PoseIndexAtStamp(const Trajectory& trajectory, double stamp_s) {
  auto it = std::lower_bound(trajectory.begin(), trajectory.end(), stamp_s - kStampTolerance_s,
                             [](const StampedPose& p, double s) { return p.stamp_s < s; });
  if (it == trajectory.end() || std::abs(it->stamp_s - stamp_s) > kStampTolerance_s) return -1;
  return static_cast<int>(it - trajectory.begin());
}

// 1. match each robot's estimate to its ground truth, 2. one SE(3) alignment
// of the team's matched positions, 3. every robot's figures under it.
KeyStamps GridStamps(const std::map<Key, Pose3>& poses, double keyframe_period_s) {
  KeyStamps stamps;
  for (const auto& [key, pose] : poses) stamps[key] = static_cast<double>(KeyIndex(key)) * keyframe_period_s;
  return stamps;
}

std::optional<Pose3> WorldFromOdometry(const RobotDataset& robot) {
  if (robot.T_world_odom) return robot.T_world_odom;
  for (const StampedPose& gt : robot.groundtruth) {
    if (auto odom = PoseAt(robot.odometry, gt.stamp_s, kEvaluationMaxGap_s); odom.ok()) {
      return gt.T_world_body * odom->Inverse();
    }
  }
  return std::nullopt;
}

StatusOr<TeamAccuracy> EvaluateTeam(const Dataset& dataset, const std::map<Key, Pose3>& estimate,
                                    const KeyStamps& stamps, const std::set<RobotId>& align_on) {
  AlignmentPairs pairs;
  const std::vector<RobotPart> parts = MatchRobots(dataset, SplitByRobot(estimate, stamps), align_on, &pairs);
  if (pairs.p_gt.size() < 3) {
    return FailedPrecondition(fmt::format("only {} estimate poses have ground truth at their stamps in {}",
                                          pairs.p_gt.size(), dataset.name));
  }
  auto alignment = AlignSE3(pairs.p_gt, pairs.p_est);
  if (!alignment.ok()) return alignment.status();
  TeamAccuracy result;
  result.T_world_team = *alignment;
  for (const RobotPart& part : parts) {
    auto robot = EvaluateRobot(part, result.T_world_team);
    if (!robot.ok()) return robot.status();
    result.robots.push_back(std::move(*robot));
  }
  return result;
}

StatusOr<double> DeadReckoningAte(const RobotDataset& data, const std::map<Key, Pose3>& T_odom_body,
                                  const KeyStamps& stamps) {
  const std::optional<Pose3> T_world_odom = WorldFromOdometry(data);
  if (!T_world_odom) return FailedPrecondition(fmt::format("robot '{}' has no ground truth", data.name));
  Trajectory dead_reckoning, groundtruth;
  for (const auto& [key, pose] : T_odom_body) {
    const auto stamp = stamps.find(key);
    if (KeyRobot(key) != data.id || stamp == stamps.end()) continue;
    auto gt = PoseAt(data.groundtruth, stamp->second, kEvaluationMaxGap_s);
    if (!gt.ok()) continue;
    groundtruth.push_back({stamp->second, *gt});
    dead_reckoning.push_back({stamp->second, *T_world_odom * pose});
  }
  std::sort(groundtruth.begin(), groundtruth.end(), [](auto& a, auto& b) { return a.stamp_s < b.stamp_s; });
  std::sort(dead_reckoning.begin(), dead_reckoning.end(), [](auto& a, auto& b) { return a.stamp_s < b.stamp_s; });
  EvaluationOptions options;
  options.max_time_diff_s = kStampTolerance_s;
  auto evaluation = EvaluateTrajectory(groundtruth, dead_reckoning, options);
  if (!evaluation.ok()) return evaluation.status();
  return evaluation->ate_rmse_m;
}

}  // namespace cmap
