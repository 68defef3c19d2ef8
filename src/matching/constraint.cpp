#include "matching/constraint.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <sstream>

#include "geometry/so3.h"

namespace cmap::matching {

const char* MatchTerminationName(MatchTermination termination) {
  switch (termination) {
    case MatchTermination::kAccepted:
      return "accepted";
    case MatchTermination::kInvalidInput:
      return "invalid_input";
    case MatchTermination::kNoLandmarksInWindow:
      return "no_landmarks_in_window";
    case MatchTermination::kTooFewCorrespondences:
      return "too_few_correspondences";
    case MatchTermination::kRansacFailed:
      return "ransac_failed";
    case MatchTermination::kIcpFailed:
      return "icp_failed";
    case MatchTermination::kTooFewInliers:
      return "too_few_inliers";
    case MatchTermination::kFitnessTooHigh:
      return "fitness_too_high";
    case MatchTermination::kDegenerate:
      return "degenerate";
  }
  return "unknown";
}

const char* RefinementName(Refinement refinement) {
  switch (refinement) {
    case Refinement::kNone:
      return "none";
    case Refinement::kIcpPointToPlane:
      return "icp_point_to_plane";
    case Refinement::kKeypointsOnly:
      return "keypoints_only";
  }
  return "unknown";
}

Matrix6d InformationFromHessian(const Matrix6d& hessian, double fitness_rmse_m,
                                const ConstraintOptions& options) {
  const double sigma = std::max(fitness_rmse_m, options.min_sigma_m);
  const Matrix6d symmetric = 0.5 * (hessian + hessian.transpose());
  return symmetric * (options.information_scale / (sigma * sigma));
}

Matrix6d PointToPointHessian(const Pose3& T_target_source,
                             const std::vector<Eigen::Vector3d>& source,
                             const std::vector<int>& inliers) {
  const Eigen::Matrix3d R = T_target_source.R();
  Matrix6d H = Matrix6d::Zero();
  for (int i : inliers) {
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = R;
    J.rightCols<3>() = -R * Hat(source[static_cast<std::size_t>(i)]);
    H += J.transpose() * J;
  }
  return 0.5 * (H + H.transpose());
}

MatchTermination ApplyGates(Refinement refinement, int inliers, double overlap,
                            double fitness_rmse_m, const Matrix6d& hessian,
                            const ConstraintOptions& options, std::string* message) {
  const bool icp = refinement == Refinement::kIcpPointToPlane;
  const int min_inliers = icp ? options.min_icp_inliers : options.min_keypoint_inliers;
  const double min_overlap = icp ? options.min_overlap : 0.0;
  const double max_rmse = icp ? options.max_fitness_rmse_m : options.max_keypoint_rmse_m;
  std::ostringstream why;
  MatchTermination result = MatchTermination::kAccepted;
  if (inliers < min_inliers || overlap < min_overlap) {
    why << inliers << " inliers (min " << min_inliers << "), overlap " << overlap << " (min "
        << min_overlap << ")";
    result = MatchTermination::kTooFewInliers;
  } else if (!(fitness_rmse_m <= max_rmse)) {
    why << "fitness rmse " << fitness_rmse_m << " m > " << max_rmse << " m";
    result = MatchTermination::kFitnessTooHigh;
  } else {
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(hessian, Eigen::EigenvaluesOnly);
    const double largest = eig.eigenvalues()(5);
    const double smallest = eig.eigenvalues()(0);
    if (!(largest > 0.0) || smallest < options.min_eigenvalue_ratio * largest) {
      why << "J^T J eigenvalues " << smallest << " .. " << largest << ": ratio below "
          << options.min_eigenvalue_ratio;
      result = MatchTermination::kDegenerate;
    }
  }
  if (message != nullptr) *message = why.str();
  return result;
}

}  // namespace cmap::matching
