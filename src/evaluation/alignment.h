// Rigid alignment of an estimated trajectory onto ground truth.
//
// Frames: ground-truth poses are T_gtworld_body, estimated poses
// T_estworld_body. The alignment is T_gtworld_estworld, so an estimated pose in
// the ground-truth frame is T_gtworld_estworld * T_estworld_body. Positions in
// metres. Pure functions, thread-safe.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "io/trajectory_io.h"

namespace cmap {

enum class AlignmentMode {
  kNone,  // compare as given: both trajectories are already in one world frame
  kSE3,   // rotation + translation by Umeyama on positions, no scale (evo --align)
};

// "none" or "se3".
const char* AlignmentModeName(AlignmentMode mode);
// Parses "none" / "se3"; kInvalidArgument naming the accepted values otherwise.
StatusOr<AlignmentMode> ParseAlignmentMode(const std::string& text);

// The T_gtworld_estworld minimising sum_k |T * p_est_k - p_gt_k|^2 (Umeyama,
// 1991, without scale, through Eigen::umeyama). p_gt[k] and p_est[k] are the
// same instant. Only positions are used, as evo does.
//
// Fails with kInvalidArgument when the vectors differ in length and with
// kFailedPrecondition for fewer than 2 pairs. With collinear (or coincident)
// estimate positions the rotation about that line is not determined; the
// result is then one of the minimisers.
StatusOr<Pose3> AlignSE3(const std::vector<Eigen::Vector3d>& p_gt,
                         const std::vector<Eigen::Vector3d>& p_est);

// Every pose of `trajectory` premultiplied by T_gtworld_estworld; stamps kept.
Trajectory TransformTrajectory(const Pose3& T_gtworld_estworld, const Trajectory& trajectory);

}  // namespace cmap
