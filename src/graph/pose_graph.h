// PoseGraph: SE(3) pose vertices, R^3 landmark vertices, and the constraints
// between them, as one value type that owns all of its data.
//
// Attitude priors: a measured direction of "up" (against gravity) in a pose's
// frame, from an IMU's roll and pitch. A rover's odometry frame is levelled
// by gravity, so roll and pitch are absolute measurements that do not drift
// (only yaw and position do); relative odometry constraints alone would let
// a team estimate tilt its keyframes freely. A prior constrains a pose's two
// tilt angles and nothing else: yaw and position stay free, so a prior never
// anchors a graph's gauge, and every frame whose z axis is "up" (each robot's
// levelled odometry frame, the team's frame, ENU) measures it alike.
//
// Frames: a pose vertex stores T_world_pose (for a single robot "world" is its
// odometry frame; in a team it is the ENU frame). A PoseConstraint measures
// T_from_to = T_world_from^-1 * T_world_to. An absolute constraint has
// from == kEnuBaseKey, the fixed base node at the identity, and measures
// T_world_to directly. A LandmarkConstraint measures a landmark's position
// in the pose's frame.
//
// Every Add* call validates its input (finite numbers, unit quaternion within
// 1e-3 — then renormalised —, symmetric positive-definite information, known
// endpoints, no duplicate vertex) and leaves the graph unchanged on failure,
// so a bad sample can never corrupt it. Not thread-safe; one owner at a time.
#pragma once

#include <map>
#include <set>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "graph/key.h"

namespace cmap {

enum class ConstraintKind {
  kOdometry,     // consecutive poses of one robot
  kLoopClosure,  // non-consecutive poses of one robot
  kSeparator,    // poses of two different robots
  kAbsolute,     // from the ENU base node to a pose
};
const char* ConstraintKindName(ConstraintKind kind);

// The kind implied by two keys: different robots -> separator; base node ->
// absolute; consecutive indices -> odometry; otherwise loop closure.
ConstraintKind ClassifyConstraint(Key from, Key to);

struct PoseConstraint {
  Key from = 0;
  Key to = 0;
  Pose3 T_from_to;
  Matrix6d information = Matrix6d::Identity();  // [translation; rotation] order
  ConstraintKind kind = ConstraintKind::kOdometry;
};

struct LandmarkConstraint {
  Key pose = 0;
  Key landmark = 0;
  Eigen::Vector3d landmark_in_pose = Eigen::Vector3d::Zero();
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

// The error is e = up_in_pose x (R_world_pose^T z_world): its norm is the
// sine of the tilt between the measured and the estimated up, so for small
// errors chi2 = information * angle^2 (two degrees of freedom).
struct AttitudePrior {
  Key pose = 0;
  Eigen::Vector3d up_in_pose = Eigen::Vector3d::UnitZ();  // unit vector
  double information = 1.0;  // 1 / sigma^2 per tilt axis, 1 / rad^2
};

class PoseGraph {
 public:
  Status AddPose(Key key, const Pose3& T_world_pose);
  Status AddLandmark(Key key, const Eigen::Vector3d& landmark_in_world);
  Status AddConstraint(const PoseConstraint& constraint);
  Status AddLandmarkConstraint(const LandmarkConstraint& constraint);
  // Fails for an unknown pose, a non-finite or non-unit (1e-3) up vector
  // (renormalised otherwise), a non-positive or non-finite information, or a
  // second prior on the same pose.
  Status AddAttitudePrior(const AttitudePrior& prior);

  // Overwrites an existing pose (the estimate changes; the graph does not).
  Status SetPose(Key key, const Pose3& T_world_pose);
  Status SetLandmark(Key key, const Eigen::Vector3d& landmark_in_world);
  // A fixed vertex is held constant by every solver (gauge, or a neighbour's
  // estimate in a distributed solve). The key must be a pose vertex.
  Status SetFixed(Key key, bool fixed = true);
  // A gauge anchor is a fixed vertex that holds only the graph's gauge:
  // position and heading. Without attitude priors that is the whole pose;
  // with them, tilt is no gauge freedom (the priors measure it), so solvers
  // keep the anchor's tilt free and the optimum does not depend on where the
  // anchor was when it was fixed. SetFixed(key, false) clears it too.
  Status SetGaugeAnchor(Key key);
  bool IsGaugeAnchor(Key key) const { return gauge_anchors_.count(key) > 0; }

  bool HasPose(Key key) const { return poses_.count(key) > 0; }
  const Pose3& pose(Key key) const { return poses_.at(key); }
  const std::map<Key, Pose3>& poses() const { return poses_; }
  const std::map<Key, Eigen::Vector3d>& landmarks() const { return landmarks_; }
  const std::vector<PoseConstraint>& constraints() const { return constraints_; }
  const std::vector<LandmarkConstraint>& landmark_constraints() const {
    return landmark_constraints_;
  }
  const std::vector<AttitudePrior>& attitude_priors() const { return attitude_priors_; }
  const std::set<Key>& fixed() const { return fixed_; }
  bool IsFixed(Key key) const { return fixed_.count(key) > 0; }
  bool HasAbsoluteConstraints() const;

  int num_poses() const { return static_cast<int>(poses_.size()); }
  int num_constraints() const { return static_cast<int>(constraints_.size()); }

 private:
  std::map<Key, Pose3> poses_;
  std::map<Key, Eigen::Vector3d> landmarks_;
  std::vector<PoseConstraint> constraints_;
  std::vector<LandmarkConstraint> landmark_constraints_;
  std::vector<AttitudePrior> attitude_priors_;
  std::set<Key> attitude_prior_keys_;
  std::set<Key> fixed_;
  std::set<Key> gauge_anchors_;  // subset of fixed_
};

// The same check AddPose applies; exposed for samples validated before use.
Status ValidatePose(const Pose3& pose);

}  // namespace cmap
