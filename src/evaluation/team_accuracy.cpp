#include "evaluation/team_accuracy.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "evaluation/alignment.h"
#include "evaluation/association.h"
#include "evaluation/trajectory_metrics.h"

namespace cmap {
namespace {

// A vertex's stamp is key index * period, exact to float rounding: 1 ms
// matches it to its ground-truth sample and never to a neighbour.
constexpr double kStampTolerance_s = 1e-3;

// One robot's estimate as a trajectory, and its stamps matched to ground truth.
struct RobotPart {
  const RobotDataset* data = nullptr;
  Trajectory estimate;
  Association association;
  bool in_team = false;  // in `align_on`: aligned with the team and given an ATE
};

// Matched positions of every robot in the team alignment, in pair order.
struct AlignmentPairs {
  std::vector<Eigen::Vector3d> p_gt, p_est;
};

bool InTeam(const std::set<RobotId>& align_on, RobotId robot) {
  return align_on.empty() || align_on.count(robot) > 0;
}

// The estimate split by robot; keys ascend within a robot, so stamps do.
std::map<RobotId, Trajectory> SplitByRobot(const std::map<Key, Pose3>& estimate,
                                           double keyframe_period_s) {
  std::map<RobotId, Trajectory> by_robot;
  for (const auto& [key, T_team_body] : estimate) {
    if (const auto robot = KeyRobot(key)) {
      by_robot[*robot].push_back(
          {static_cast<double>(KeyIndex(key)) * keyframe_period_s, T_team_body});
    }
  }
  return by_robot;
}

// The robots with estimate poses at ground-truth stamps, in dataset order;
// the team's pairs are appended to `pairs`.
std::vector<RobotPart> MatchRobots(const Dataset& dataset, std::map<RobotId, Trajectory> by_robot,
                                   const std::set<RobotId>& align_on, AlignmentPairs* pairs) {
  std::vector<RobotPart> parts;
  for (const RobotDataset& data : dataset.robots) {
    const auto it = by_robot.find(data.id);
    if (it == by_robot.end()) continue;
    auto association = Associate(data.groundtruth, it->second, kStampTolerance_s);
    if (!association.ok()) continue;  // no estimate pose at a ground-truth stamp
    // Dead reckoning is indexed like ground truth; pairs past it are unusable.
    std::erase_if(association->pairs,
                  [&](const AssociatedPair& p) { return p.gt_index >= data.odometry.size(); });
    if (association->pairs.empty()) continue;
    RobotPart part{&data, std::move(it->second), std::move(*association),
                   InTeam(align_on, data.id)};
    if (part.in_team) {
      for (const AssociatedPair& p : part.association.pairs) {
        pairs->p_gt.push_back(data.groundtruth[p.gt_index].T_world_body.translation);
        pairs->p_est.push_back(part.estimate[p.est_index].T_world_body.translation);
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
  Trajectory matched_estimate, dead_reckoning;
  for (const AssociatedPair& p : part.association.pairs) {
    matched_estimate.push_back(part.estimate[p.est_index]);
    dead_reckoning.push_back({data.groundtruth[p.gt_index].stamp_s,
                              data.T_world_odom * data.odometry[p.gt_index].T_world_body});
  }
  EvaluationOptions options;  // no alignment of its own: the team's is applied
  options.max_time_diff_s = kStampTolerance_s;
  auto odometry = EvaluateTrajectory(data.groundtruth, dead_reckoning, options);
  if (!odometry.ok()) return odometry.status();
  RobotAccuracy a;
  a.name = data.name;
  a.robot = data.id;
  a.poses = static_cast<int>(part.association.pairs.size());
  a.distance_m = odometry->distance_m;
  a.ate_odometry_m = odometry->ate_rmse_m;
  a.drift_odometry_percent = odometry->distance_m > 0 ? odometry->drift_percent : 0.0;
  EvaluationOptions self_aligned = options;
  self_aligned.alignment = AlignmentMode::kSE3;
  // Fails only below 2 poses, where no alignment exists: the figure is absent.
  if (auto aligned = EvaluateTrajectory(data.groundtruth, dead_reckoning, self_aligned);
      aligned.ok()) {
    a.ate_odometry_aligned_m = aligned->ate_rmse_m;
  }
  if (part.in_team) {
    auto team = EvaluateTrajectory(data.groundtruth,
                                   TransformTrajectory(T_world_team, matched_estimate), options);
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
StatusOr<TeamAccuracy> EvaluateTeam(const Dataset& dataset, const std::map<Key, Pose3>& estimate,
                                    double keyframe_period_s, const std::set<RobotId>& align_on) {
  AlignmentPairs pairs;
  const std::vector<RobotPart> parts =
      MatchRobots(dataset, SplitByRobot(estimate, keyframe_period_s), align_on, &pairs);
  if (pairs.p_gt.size() < 3) {
    return FailedPrecondition(fmt::format("only {} estimate poses match ground-truth stamps of {}",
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
                                  double keyframe_period_s) {
  Trajectory dead_reckoning;
  for (const auto& [key, pose] : T_odom_body) {
    if (KeyRobot(key) == data.id) {
      dead_reckoning.push_back({static_cast<double>(KeyIndex(key)) * keyframe_period_s, data.T_world_odom * pose});
    }
  }
  EvaluationOptions options;
  options.max_time_diff_s = kStampTolerance_s;
  auto evaluation = EvaluateTrajectory(data.groundtruth, dead_reckoning, options);
  if (!evaluation.ok()) return evaluation.status();
  return evaluation->ate_rmse_m;
}

}  // namespace cmap
