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
};

}  // namespace

int PoseIndexAtStamp(const Trajectory& trajectory, double stamp_s) {
  auto it = std::lower_bound(trajectory.begin(), trajectory.end(), stamp_s - kStampTolerance_s,
                             [](const StampedPose& p, double s) { return p.stamp_s < s; });
  if (it == trajectory.end() || std::abs(it->stamp_s - stamp_s) > kStampTolerance_s) return -1;
  return static_cast<int>(it - trajectory.begin());
}

StatusOr<TeamAccuracy> EvaluateTeam(const Dataset& dataset, const std::map<Key, Pose3>& estimate,
                                    double keyframe_period_s, const std::set<RobotId>& align_on) {
  std::map<RobotId, Trajectory> by_robot;  // keys ascend within a robot, so stamps do
  for (const auto& [key, T_team_body] : estimate) {
    if (const auto robot = KeyRobot(key)) {
      by_robot[*robot].push_back({static_cast<double>(KeyIndex(key)) * keyframe_period_s, T_team_body});
    }
  }
  std::vector<RobotPart> parts;
  std::vector<Eigen::Vector3d> p_gt, p_est;
  for (const RobotDataset& data : dataset.robots) {
    const auto it = by_robot.find(data.id);
    if (it == by_robot.end()) continue;
    auto association = Associate(data.groundtruth, it->second, kStampTolerance_s);
    if (!association.ok()) continue;  // no estimate pose at a ground-truth stamp
    // Dead reckoning is indexed like ground truth; pairs past it are unusable.
    std::erase_if(association->pairs, [&](const AssociatedPair& p) { return p.gt_index >= data.odometry.size(); });
    if (association->pairs.empty()) continue;
    if (align_on.empty() || align_on.count(data.id)) {
      for (const AssociatedPair& p : association->pairs) {
        p_gt.push_back(data.groundtruth[p.gt_index].T_world_body.translation);
        p_est.push_back(it->second[p.est_index].T_world_body.translation);
      }
    }
    parts.push_back({&data, it->second, std::move(*association)});
  }
  if (p_gt.size() < 3) {
    return FailedPrecondition(fmt::format("only {} estimate poses match ground-truth stamps of {}",
                                          p_gt.size(), dataset.name));
  }
  auto alignment = AlignSE3(p_gt, p_est);
  if (!alignment.ok()) return alignment.status();
  TeamAccuracy result;
  result.T_world_team = *alignment;
  EvaluationOptions options;  // no alignment of its own: the team's is applied
  options.max_time_diff_s = kStampTolerance_s;
  for (const RobotPart& part : parts) {
    const RobotDataset& data = *part.data;
    Trajectory matched_estimate, dead_reckoning;
    for (const AssociatedPair& p : part.association.pairs) {
      matched_estimate.push_back(part.estimate[p.est_index]);
      dead_reckoning.push_back({data.groundtruth[p.gt_index].stamp_s,
                                data.T_world_odom * data.odometry[p.gt_index].T_world_body});
    }
    auto odometry = EvaluateTrajectory(data.groundtruth, dead_reckoning, options);
    if (!odometry.ok()) return odometry.status();
    RobotAccuracy a;
    a.name = data.name;
    a.robot = data.id;
    a.poses = static_cast<int>(part.association.pairs.size());
    a.distance_m = odometry->distance_m;
    a.ate_odometry_m = odometry->ate_rmse_m;
    a.drift_odometry_percent = odometry->distance_m > 0 ? odometry->drift_percent : 0.0;
    if (align_on.empty() || align_on.count(a.robot)) {
      auto team = EvaluateTrajectory(data.groundtruth, TransformTrajectory(result.T_world_team, matched_estimate),
                                     options);
      if (!team.ok()) return team.status();
      a.ate_m = team->ate_rmse_m;
    }
    result.robots.push_back(a);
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
