#include "graph/pose_graph.h"

#include <cmath>

#include "graph/information.h"

namespace cmap {

const char* ConstraintKindName(ConstraintKind kind) {
  switch (kind) {
    case ConstraintKind::kOdometry: return "odometry";
    case ConstraintKind::kLoopClosure: return "loop_closure";
    case ConstraintKind::kSeparator: return "separator";
    case ConstraintKind::kAbsolute: return "absolute";
  }
  return "unknown";
}

ConstraintKind ClassifyConstraint(Key from, Key to) {
  if (from == kEnuBaseKey || to == kEnuBaseKey) return ConstraintKind::kAbsolute;
  if ((from >> 56) != (to >> 56)) return ConstraintKind::kSeparator;
  const auto a = KeyIndex(from), b = KeyIndex(to);
  return (a + 1 == b || b + 1 == a) ? ConstraintKind::kOdometry : ConstraintKind::kLoopClosure;
}

Status ValidatePose(const Pose3& pose) {
  if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite()) {
    return InvalidArgument("pose has non-finite values");
  }
  if (std::abs(pose.rotation.norm() - 1.0) > 1e-3) {
    return InvalidArgument("pose quaternion is not unit (norm " +
                           std::to_string(pose.rotation.norm()) + ")");
  }
  return Status::Ok();
}

Status PoseGraph::AddPose(Key key, const Pose3& T_world_pose) {
  if (key == kEnuBaseKey) return InvalidArgument("the ENU base node is not a pose vertex");
  CMAP_RETURN_IF_ERROR(ValidatePose(T_world_pose));
  if (!poses_.emplace(key, T_world_pose.Normalized()).second) {
    return InvalidArgument("duplicate pose vertex " + KeyToString(key));
  }
  return Status::Ok();
}

Status PoseGraph::AddLandmark(Key key, const Eigen::Vector3d& landmark_in_world) {
  if (!landmark_in_world.allFinite()) return InvalidArgument("landmark has non-finite values");
  if (poses_.count(key)) return InvalidArgument("landmark key is a pose " + KeyToString(key));
  if (!landmarks_.emplace(key, landmark_in_world).second) {
    return InvalidArgument("duplicate landmark vertex " + KeyToString(key));
  }
  return Status::Ok();
}

Status PoseGraph::SetPose(Key key, const Pose3& T_world_pose) {
  auto it = poses_.find(key);
  if (it == poses_.end()) return NotFound("no pose vertex " + KeyToString(key));
  CMAP_RETURN_IF_ERROR(ValidatePose(T_world_pose));
  it->second = T_world_pose.Normalized();
  return Status::Ok();
}

Status PoseGraph::SetLandmark(Key key, const Eigen::Vector3d& landmark_in_world) {
  auto it = landmarks_.find(key);
  if (it == landmarks_.end()) return NotFound("no landmark vertex " + KeyToString(key));
  if (!landmark_in_world.allFinite()) return InvalidArgument("landmark has non-finite values");
  it->second = landmark_in_world;
  return Status::Ok();
}

Status PoseGraph::AddAttitudePrior(const AttitudePrior& prior) {
  const std::string what = "attitude prior on " + KeyToString(prior.pose);
  if (!poses_.count(prior.pose)) return InvalidArgument(what + ": unknown pose");
  if (!prior.up_in_pose.allFinite() || std::abs(prior.up_in_pose.norm() - 1.0) > 1e-3)
    return InvalidArgument(what + ": up vector is not a finite unit vector");
  if (!std::isfinite(prior.information) || !(prior.information > 0.0))
    return InvalidArgument(what + ": information must be positive and finite");
  if (!attitude_prior_keys_.insert(prior.pose).second) return InvalidArgument(what + ": duplicate");
  AttitudePrior stored = prior;
  stored.up_in_pose.normalize();
  attitude_priors_.push_back(stored);
  return Status::Ok();
}

Status PoseGraph::SetFixed(Key key, bool fixed) {
  if (!poses_.count(key)) return NotFound("cannot fix unknown pose " + KeyToString(key));
  if (fixed) {
    fixed_.insert(key);
  } else {
    fixed_.erase(key);
    gauge_anchors_.erase(key);
  }
  return Status::Ok();
}

Status PoseGraph::SetGaugeAnchor(Key key) {
  CMAP_RETURN_IF_ERROR(SetFixed(key));
  gauge_anchors_.insert(key);
  return Status::Ok();
}

Status PoseGraph::AddConstraint(const PoseConstraint& c) {
  const std::string name = KeyToString(c.from) + "->" + KeyToString(c.to);
  if (c.from == c.to) return InvalidArgument("constraint " + name + " joins a vertex to itself");
  if (c.to == kEnuBaseKey) return InvalidArgument("constraint " + name + " must start at the base");
  if (c.from != kEnuBaseKey && !poses_.count(c.from)) {
    return NotFound("constraint " + name + " names unknown vertex " + KeyToString(c.from));
  }
  if (!poses_.count(c.to)) {
    return NotFound("constraint " + name + " names unknown vertex " + KeyToString(c.to));
  }
  if (Status s = ValidatePose(c.T_from_to); !s.ok()) {
    return InvalidArgument("constraint " + name + ": " + s.message());
  }
  if (Status s = CheckInformation(c.information); !s.ok()) {
    return InvalidArgument("constraint " + name + ": " + s.message());
  }
  PoseConstraint stored = c;
  stored.T_from_to = c.T_from_to.Normalized();
  stored.information = 0.5 * (c.information + c.information.transpose());
  constraints_.push_back(stored);
  return Status::Ok();
}

Status PoseGraph::AddLandmarkConstraint(const LandmarkConstraint& c) {
  const std::string name = KeyToString(c.pose) + "->" + KeyToString(c.landmark);
  if (!poses_.count(c.pose)) return NotFound("landmark constraint " + name + ": unknown pose");
  if (!landmarks_.count(c.landmark)) {
    return NotFound("landmark constraint " + name + ": unknown landmark");
  }
  if (!c.landmark_in_pose.allFinite()) {
    return InvalidArgument("landmark constraint " + name + " has non-finite values");
  }
  if (Status s = CheckInformation3(c.information); !s.ok()) {
    return InvalidArgument("landmark constraint " + name + ": " + s.message());
  }
  landmark_constraints_.push_back(c);
  return Status::Ok();
}

bool PoseGraph::HasAbsoluteConstraints() const {
  for (const auto& c : constraints_)
    if (c.from == kEnuBaseKey) return true;
  return false;
}

}  // namespace cmap
