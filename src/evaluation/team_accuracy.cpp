#include "evaluation/team_accuracy.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "evaluation/alignment.h"

namespace cmap {
namespace {

// Ground truth and odometry at one estimate pose.
struct Match {
  Pose3 T_world_body;  // ground truth
  Pose3 T_world_dead_reckoning;
  Pose3 T_team_body;  // the estimate
};

double Rmse(const std::vector<Match>& matches, const Pose3& T_world_team, bool odometry) {
  double sum = 0.0;
  for (const Match& m : matches) {
    const Eigen::Vector3d p = odometry ? m.T_world_dead_reckoning.translation
                                       : (T_world_team * m.T_team_body).translation;
    sum += (p - m.T_world_body.translation).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(matches.size()));
}

}  // namespace

int PoseIndexAtStamp(const Trajectory& trajectory, double stamp_s) {
  auto it = std::lower_bound(trajectory.begin(), trajectory.end(), stamp_s - 1e-3,
                             [](const StampedPose& p, double s) { return p.stamp_s < s; });
  if (it == trajectory.end() || std::abs(it->stamp_s - stamp_s) > 1e-3) return -1;
  return static_cast<int>(it - trajectory.begin());
}

StatusOr<TeamAccuracy> EvaluateTeam(const Dataset& dataset, const std::map<Key, Pose3>& estimate,
                                    double keyframe_period_s, const std::set<RobotId>& align_on) {
  std::vector<std::vector<Match>> per_robot(dataset.robots.size());
  std::vector<Eigen::Vector3d> p_gt, p_est;
  for (const auto& [key, T_team_body] : estimate) {
    const auto robot = KeyRobot(key);
    for (std::size_t r = 0; robot && r < dataset.robots.size(); ++r) {
      const RobotDataset& data = dataset.robots[r];
      if (data.id != *robot) continue;
      const int i = PoseIndexAtStamp(data.groundtruth, static_cast<double>(KeyIndex(key)) * keyframe_period_s);
      if (i < 0 || i >= static_cast<int>(data.odometry.size())) break;
      const std::size_t k = static_cast<std::size_t>(i);
      per_robot[r].push_back({data.groundtruth[k].T_world_body,
                              data.T_world_odom * data.odometry[k].T_world_body, T_team_body});
      if (!align_on.empty() && !align_on.count(data.id)) break;
      p_gt.push_back(data.groundtruth[k].T_world_body.translation);
      p_est.push_back(T_team_body.translation);
    }
  }
  if (p_gt.size() < 3) {
    return FailedPrecondition(fmt::format("only {} estimate poses match ground-truth stamps of {}",
                                          p_gt.size(), dataset.name));
  }
  auto alignment = AlignSE3(p_gt, p_est);
  if (!alignment.ok()) return alignment.status();
  TeamAccuracy result;
  result.T_world_team = *alignment;
  for (std::size_t r = 0; r < dataset.robots.size(); ++r) {
    const std::vector<Match>& matches = per_robot[r];
    if (matches.empty()) continue;
    RobotAccuracy a;
    a.name = dataset.robots[r].name;
    a.robot = dataset.robots[r].id;
    a.poses = static_cast<int>(matches.size());
    for (std::size_t k = 1; k < matches.size(); ++k) {
      a.distance_m += (matches[k].T_world_body.translation - matches[k - 1].T_world_body.translation).norm();
    }
    a.ate_odometry_m = Rmse(matches, result.T_world_team, true);
    if (align_on.empty() || align_on.count(a.robot)) a.ate_m = Rmse(matches, result.T_world_team, false);
    const Match& last = matches.back();
    a.drift_odometry_percent = a.distance_m > 0
        ? 100.0 * (last.T_world_dead_reckoning.translation - last.T_world_body.translation).norm() / a.distance_m
        : 0.0;
    result.robots.push_back(a);
  }
  return result;
}

}  // namespace cmap
