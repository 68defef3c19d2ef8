// Accuracy of a team estimate against a dataset's ground truth: what the
// seed paper reports per robot (ATE of odometry, ATE after optimisation,
// distance travelled).
//
// Frames: the team estimate is in the team frame (the gauge robot's odometry
// frame, which no estimator can relate to the world). It is aligned onto
// ground truth with ONE rigid transform for the whole team (Umeyama over
// every robot's poses), so an error between robots is never aligned away.
// Odometry is compared two ways, at the same matched stamps:
//  - unaligned (ate_odometry_m): dead reckoning from each robot's true start
//    pose (WorldFromOdometry * T_odom_body), the drift a robot has without
//    the team, as the seed paper reports it;
//  - aligned (ate_odometry_aligned_m): the same dead reckoning given an
//    SE(3) alignment of its own onto ground truth (Umeyama, as the estimate
//    gets), so neither side of the ratio is favoured by the alignment alone.
//    Each robot's odometry is aligned ON ITS OWN: robots' odometry frames are
//    unrelated (each starts where its robot was switched on), so no single
//    transform can map them all into the world without the ground-truth
//    start poses. This gives odometry 6 degrees of freedom per robot against
//    6 for the whole team estimate, so ate_ratio_aligned leans towards
//    odometry: what it shows the team adding is a lower bound.
// Both are evaluated at the estimate's poses only, by EvaluateTrajectory
// (trajectory_metrics.h), so ATE, distance and drift mean what `cmap eval`
// reports. A vertex's stamp comes from KeyStamps (the front end's keyframe
// stamps; GridStamps for a graph on the simulator's grid); ground truth and
// odometry are read at it by PoseAt (trajectory_interpolation.h), so they may
// run at rates of their own. Pure functions, thread-safe.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "graph/key.h"
#include "io/dataset.h"

namespace cmap {

struct RobotAccuracy {
  std::string name;
  RobotId robot = 0;
  int poses = 0;                  // estimate poses matched to ground truth
  double distance_m = 0.0;        // ground-truth path length from the first matched pose to the last
  double ate_odometry_m = 0.0;    // RMSE of dead reckoning from the true start
  // RMSE of the same dead reckoning after its own SE(3) alignment (see the
  // file comment); nullopt with fewer than 2 matched poses (no alignment).
  std::optional<double> ate_odometry_aligned_m;
  // RMSE of the aligned team estimate; nullopt for a robot outside
  // `align_on` (not connected to the team, so its frame is its own).
  std::optional<double> ate_m;
  // ate_m / ate_odometry_m and ate_m / ate_odometry_aligned_m (below 1: the
  // team did better than the robot alone); nullopt without ate_m or when the
  // odometry figure is missing or below 1e-9 m (exact odometry: no ratio).
  std::optional<double> ate_ratio;
  std::optional<double> ate_ratio_aligned;
  double drift_odometry_percent = 0.0;  // final odometry error / distance
};

struct TeamAccuracy {
  Pose3 T_world_team;  // the alignment applied to the estimate
  std::vector<RobotAccuracy> robots;  // dataset order; robots without estimate poses are absent
};

// The stamp (robot clock, seconds) of each vertex, by key.
using KeyStamps = std::map<Key, double>;
// Stamps of a graph on the simulator's grid: key index * keyframe_period_s.
KeyStamps GridStamps(const std::map<Key, Pose3>& poses, double keyframe_period_s);

// Ground truth and odometry are read at most this far from a sample on
// either side (PoseAt's max_gap_s): a vertex in a longer gap is not scored.
inline constexpr double kEvaluationMaxGap_s = 0.5;

// Index of `trajectory`'s pose at `stamp_s` (within 1 ms), or -1. Stamps
// must ascend (binary search).
int PoseIndexAtStamp(const Trajectory& trajectory, double stamp_s);

// T_world_odom of a robot, for evaluation: the dataset's when it has one,
// else what its first ground-truth pose and the odometry at that stamp say;
// nullopt without ground truth (nothing to score against).
std::optional<Pose3> WorldFromOdometry(const RobotDataset& robot);

// Fails when no estimate pose has ground truth at its stamp or fewer than 3
// have in all (no alignment). Poses without a stamp in `stamps` are not
// scored. The alignment uses the robots in `align_on` (empty: all): a robot
// with no separator to the others sits in a frame of its own, and aligning
// it with the team would spoil everyone's ATE. Robots without ground truth
// are left out.
StatusOr<TeamAccuracy> EvaluateTeam(const Dataset& dataset, const std::map<Key, Pose3>& estimate,
                                    const KeyStamps& stamps, const std::set<RobotId>& align_on = {});

// RMSE of a robot's own dead reckoning (poses in its odometry frame, by
// vertex key; e.g. a front end's initial graph) started from the true start
// pose, as ate_odometry_m is for the recorded odometry. Fails when fewer
// than 3 poses have ground truth at their stamps.
StatusOr<double> DeadReckoningAte(const RobotDataset& data, const std::map<Key, Pose3>& T_odom_body,
                                  const KeyStamps& stamps);

}  // namespace cmap
