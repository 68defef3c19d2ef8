#include "report/robot_results.h"

#include <fmt/format.h>

#include <cmath>
#include <algorithm>

#include "evaluation/alignment.h"
#include "evaluation/team_accuracy.h"
#include "io/trajectory_interpolation.h"

namespace cmap::report {
namespace {

// Ground truth is read at the estimate's stamps: a pair is exact up to float rounding.
constexpr double kStampTolerance_s = 1e-3;

const RobotDataset* FindRobot(const Dataset& dataset, RobotId id) {
  for (const RobotDataset& r : dataset.robots) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

// Step 1: one rigid transform for the whole team, fitted (Umeyama) over every
// team robot's positions matched to ground truth, as EvaluateTeam fits it.
StatusOr<Pose3> TeamAlignment(const Dataset& dataset, const std::vector<RobotRunSummary>& robots,
                              const std::vector<Trajectory>& estimates) {
  std::vector<Eigen::Vector3d> p_gt, p_est;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const RobotDataset* data = FindRobot(dataset, robots[i].robot);
    if (!robots[i].in_team || data == nullptr || estimates[i].empty()) continue;
    for (const StampedPose& e : estimates[i]) {
      auto gt = PoseAt(data->groundtruth, e.stamp_s, kEvaluationMaxGap_s);
      if (!gt.ok()) continue;  // scored (and a robot with nothing to score named) below
      p_gt.push_back(gt->translation);
      p_est.push_back(e.T_world_body.translation);
    }
  }
  if (p_gt.size() < 3) {
    return FailedPrecondition(fmt::format("only {} team estimate poses match ground-truth stamps of {}",
                                          p_gt.size(), dataset.name));
  }
  return AlignSE3(p_gt, p_est);
}

Trajectory DeadReckoning(const RobotDataset& data) {
  const Pose3 T_world_odom = WorldFromOdometry(data).value_or(Pose3());
  Trajectory out;
  for (const StampedPose& p : data.odometry) out.push_back({p.stamp_s, T_world_odom * p.T_world_body});
  return out;
}

StatusOr<RobotResult> EvaluateOne(const RobotDataset& data, const RobotRunSummary& run,
                                  const Trajectory& estimate,
                                  const std::optional<Pose3>& T_world_team) {
  RobotResult r;
  r.run = run;
  r.groundtruth = data.groundtruth;
  r.odometry_in_world = DeadReckoning(data);
  EvaluationOptions options;
  options.max_time_diff_s = kStampTolerance_s;
  EvaluationOptions own = options;
  own.alignment = AlignmentMode::kSE3;
  r.own_alignment = !T_world_team.has_value();
  // Ground truth at the estimate's stamps, so both are scored on the same instants.
  const Trajectory groundtruth = ResampleAt(data.groundtruth, estimate, kEvaluationMaxGap_s);
  auto est = T_world_team ? EvaluateTrajectory(groundtruth, TransformTrajectory(*T_world_team, estimate), options)
                          : EvaluateTrajectory(groundtruth, estimate, own);
  if (!est.ok()) return Status(est.status().code(), run.name + ": " + est.status().message());
  r.estimate_errors = std::move(*est);
  r.estimate_in_world =
      TransformTrajectory(T_world_team ? *T_world_team : r.estimate_errors.T_gtworld_estworld, estimate);
  auto odom = EvaluateTrajectory(groundtruth, ResampleAt(r.odometry_in_world, groundtruth, kEvaluationMaxGap_s),
                                 options);
  if (!odom.ok()) return Status(odom.status().code(), run.name + " odometry: " + odom.status().message());
  r.odometry_errors = std::move(*odom);
  return r;
}

}  // namespace

StatusOr<std::vector<RobotResult>> EvaluateRobots(const Dataset& dataset,
                                                  const std::vector<RobotRunSummary>& robots,
                                                  const std::vector<Trajectory>& estimates) {
  if (robots.size() != estimates.size()) return InvalidArgument("one estimate per robot is needed");
  if (std::none_of(dataset.robots.begin(), dataset.robots.end(),
                   [](const RobotDataset& r) { return r.has_groundtruth(); })) {
    std::vector<RobotResult> unscored(robots.size());
    for (std::size_t i = 0; i < robots.size(); ++i) {
      unscored[i].run = robots[i];
      unscored[i].estimate_in_world = estimates[i];
      unscored[i].scored = false;
    }
    return unscored;
  }
  std::optional<Pose3> T_world_team;
  if (std::any_of(robots.begin(), robots.end(), [](const RobotRunSummary& r) { return r.in_team; })) {
    auto alignment = TeamAlignment(dataset, robots, estimates);
    if (!alignment.ok()) return alignment.status();
    T_world_team = *alignment;
  }
  std::vector<RobotResult> results;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const RobotDataset* data = FindRobot(dataset, robots[i].robot);
    if (data == nullptr) {
      return InvalidArgument(fmt::format("robot {} (id {}) is not in dataset {}", robots[i].name,
                                         robots[i].robot, dataset.name));
    }
    auto r = EvaluateOne(*data, robots[i], estimates[i],
                         robots[i].in_team ? T_world_team : std::nullopt);
    if (!r.ok()) return r.status();
    results.push_back(std::move(*r));
  }
  return results;
}

}  // namespace cmap::report
