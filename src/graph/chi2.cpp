#include "graph/chi2.h"

#include "graph/se3_error.h"

namespace cmap {

Vector6d ConstraintError(const PoseConstraint& c, const Pose3& T_world_from,
                         const Pose3& T_world_to) {
  const Pose3 from = c.from == kEnuBaseKey ? Pose3::Identity() : T_world_from;
  return G2oSe3Error<double>(from.translation.data(), from.rotation.coeffs().data(),
                             T_world_to.translation.data(), T_world_to.rotation.coeffs().data(),
                             c.T_from_to.translation, c.T_from_to.rotation);
}

double ConstraintChi2(const PoseConstraint& c, const Pose3& T_world_from, const Pose3& T_world_to) {
  const Vector6d e = ConstraintError(c, T_world_from, T_world_to);
  return e.dot(c.information * e);
}

Eigen::Vector3d AttitudePriorError(const AttitudePrior& prior, const Pose3& T_world_pose) {
  return prior.up_in_pose.cross(T_world_pose.rotation.conjugate() * Eigen::Vector3d::UnitZ());
}

double AttitudePriorChi2(const AttitudePrior& prior, const Pose3& T_world_pose) {
  return prior.information * AttitudePriorError(prior, T_world_pose).squaredNorm();
}

double GraphChi2(const PoseGraph& graph) {
  double chi2 = 0.0;
  const Pose3 identity;
  for (const auto& c : graph.constraints()) {
    const Pose3& from = c.from == kEnuBaseKey ? identity : graph.pose(c.from);
    chi2 += ConstraintChi2(c, from, graph.pose(c.to));
  }
  for (const auto& lc : graph.landmark_constraints()) {
    const Pose3& T = graph.pose(lc.pose);
    const Eigen::Vector3d e =
        T.rotation.conjugate() * (graph.landmarks().at(lc.landmark) - T.translation) -
        lc.landmark_in_pose;
    chi2 += e.dot(lc.information * e);
  }
  for (const AttitudePrior& prior : graph.attitude_priors())
    chi2 += AttitudePriorChi2(prior, graph.pose(prior.pose));
  return chi2;
}

}  // namespace cmap
