// chi2 of a pose graph in g2o's convention (see se3_error.h).
//
// Landmark constraints add e^T * information * e with
// e = R_world_pose^T (landmark - t_world_pose) - landmark_in_pose.
#pragma once

#include "graph/pose_graph.h"

namespace cmap {

// The error vector of one constraint evaluated at the two given poses.
// T_world_from is ignored (taken as identity) for absolute constraints.
Vector6d ConstraintError(const PoseConstraint& c, const Pose3& T_world_from,
                         const Pose3& T_world_to);
double ConstraintChi2(const PoseConstraint& c, const Pose3& T_world_from, const Pose3& T_world_to);

// An attitude prior's error (pose_graph.h) and chi2 at T_world_pose.
Eigen::Vector3d AttitudePriorError(const AttitudePrior& prior, const Pose3& T_world_pose);
double AttitudePriorChi2(const AttitudePrior& prior, const Pose3& T_world_pose);

// Sum over every constraint and attitude prior of `graph` at the graph's current poses.
double GraphChi2(const PoseGraph& graph);

}  // namespace cmap
