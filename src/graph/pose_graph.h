// PoseGraph: SE(3) pose vertices, R^3 landmark vertices, and the constraints
// between them, as one value type that owns all of its data.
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

class PoseGraph {
 public:
  Status AddPose(Key key, const Pose3& T_world_pose);
  Status AddLandmark(Key key, const Eigen::Vector3d& landmark_in_world);
  Status AddConstraint(const PoseConstraint& constraint);
  Status AddLandmarkConstraint(const LandmarkConstraint& constraint);

  // Overwrites an existing pose (the estimate changes; the graph does not).
  Status SetPose(Key key, const Pose3& T_world_pose);
  Status SetLandmark(Key key, const Eigen::Vector3d& landmark_in_world);
  // A fixed vertex is held constant by every solver (gauge, or a neighbour's
  // estimate in a distributed solve). The key must be a pose vertex.
  Status SetFixed(Key key, bool fixed = true);

  bool HasPose(Key key) const { return poses_.count(key) > 0; }
  const Pose3& pose(Key key) const { return poses_.at(key); }
  const std::map<Key, Pose3>& poses() const { return poses_; }
  const std::map<Key, Eigen::Vector3d>& landmarks() const { return landmarks_; }
  const std::vector<PoseConstraint>& constraints() const { return constraints_; }
  const std::vector<LandmarkConstraint>& landmark_constraints() const {
    return landmark_constraints_;
  }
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
  std::set<Key> fixed_;
};

// The same check AddPose applies; exposed for samples validated before use.
Status ValidatePose(const Pose3& pose);

}  // namespace cmap
