#include "graph/covariance.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace cmap {

StatusOr<Matrix6d> InformationFromCovariance(const Matrix6d& covariance) {
  if (!covariance.allFinite()) return InvalidArgument("covariance has non-finite entries");
  const double scale = std::max(covariance.cwiseAbs().maxCoeff(), 1e-300);
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return InvalidArgument("covariance is not symmetric");
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (covariance + covariance.transpose()));
  if (eig.info() != Eigen::Success) return InvalidArgument("covariance has no eigendecomposition");
  const double smallest = eig.eigenvalues().minCoeff(), largest = eig.eigenvalues().maxCoeff();
  if (!(smallest > 0.0)) {
    return InvalidArgument(fmt::format("covariance is not positive definite (smallest eigenvalue {:.3g})", smallest));
  }
  if (largest > kMaxCovarianceCondition * smallest) {
    return InvalidArgument(fmt::format("covariance is singular to working precision (condition number {:.3g} > {:.0e})",
                                       largest / smallest, kMaxCovarianceCondition));
  }
  const Vector6d inverse_eigenvalues = eig.eigenvalues().cwiseInverse();
  const Matrix6d information = eig.eigenvectors() * inverse_eigenvalues.asDiagonal() * eig.eigenvectors().transpose();
  if (!information.allFinite()) return InvalidArgument("information has non-finite entries");
  return Matrix6d(0.5 * (information + information.transpose()));
}

}  // namespace cmap
