// Per robot, what the report shows: its ground truth, its dead reckoning and
// its optimised estimate in the world frame, and the errors of both, computed
// by the evaluation module exactly as `cmap swarm` and `cmap map` do:
//  - the team's estimates are aligned onto ground truth with ONE rigid
//    transform (EvaluateTeam over the robots in the team), a robot outside
//    the team with an SE(3) alignment of its own (flagged own_alignment);
//  - odometry is dead reckoning from the true start pose
//    (T_world_odom * T_odom_body), unaligned, at the estimate's stamps;
//  - both are scored by EvaluateTrajectory at the same stamps (ATE, rotation
//    RMSE, MAE/MSE per axis, drift over the distance travelled).
// Pure functions; thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "evaluation/trajectory_metrics.h"
#include "io/dataset.h"
#include "report/run_summary.h"

namespace cmap::report {

struct RobotResult {
  RobotRunSummary run;              // what the run recorded about the robot
  Trajectory groundtruth;           // T_world_body, every sample of the recording
  Trajectory odometry_in_world;     // dead reckoning from the true start, every sample
  Trajectory estimate_in_world;     // the aligned estimate, its own stamps
  TrajectoryErrors odometry_errors;  // dead reckoning at the estimate's stamps
  TrajectoryErrors estimate_errors;  // the aligned estimate
  bool own_alignment = false;       // not in the team: aligned on its own
  // False for a recording without ground truth: only estimate_in_world (the
  // team's frame, unaligned) is set; nothing could be scored.
  bool scored = true;
};

// `estimates[i]` is robots[i]'s estimate (T_team_body at the recording's
// stamps). Fails naming the robot when it is not in the dataset, when it has
// no ground truth at any estimate stamp, or when the team has fewer than 3
// such poses to align on. A dataset with no ground truth at all gives
// unscored results instead.
StatusOr<std::vector<RobotResult>> EvaluateRobots(const Dataset& dataset,
                                                  const std::vector<RobotRunSummary>& robots,
                                                  const std::vector<Trajectory>& estimates);

}  // namespace cmap::report
