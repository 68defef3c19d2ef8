#include "graph/information.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

namespace cmap {
namespace {

template <int N>
Status CheckSymmetricPositiveDefinite(const Eigen::Matrix<double, N, N>& m) {
  if (!m.allFinite()) return InvalidArgument("information matrix has non-finite entries");
  const double scale = std::max(m.cwiseAbs().maxCoeff(), 1e-300);
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return InvalidArgument("information matrix is not symmetric");
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(m, Eigen::EigenvaluesOnly);
  const double min_eig = eig.eigenvalues().minCoeff();
  if (!(min_eig > 0.0)) {
    std::ostringstream os;
    os << "information matrix is not positive definite (smallest eigenvalue " << min_eig << ")";
    return InvalidArgument(os.str());
  }
  return Status::Ok();
}

Eigen::Matrix3d ClampBlock(const Eigen::Matrix3d& block, const InformationRepair& options) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (block + block.transpose()));
  Eigen::Vector3d values = eig.eigenvalues();
  const double floor =
      std::max(options.absolute_floor, options.relative_floor * std::max(values.maxCoeff(), 0.0));
  values = values.cwiseMax(floor);
  return eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

Status CheckInformation(const Matrix6d& information) {
  return CheckSymmetricPositiveDefinite<6>(information);
}

Status CheckInformation3(const Eigen::Matrix3d& information) {
  return CheckSymmetricPositiveDefinite<3>(information);
}

Matrix6d RepairInformation(const Matrix6d& information, const InformationRepair& options) {
  Matrix6d out = Matrix6d::Zero();
  out.block<3, 3>(0, 0) = ClampBlock(information.block<3, 3>(0, 0), options);
  out.block<3, 3>(3, 3) = ClampBlock(information.block<3, 3>(3, 3), options);
  return out;
}

Eigen::Matrix<double, 21, 1> UpperTriangle(const Matrix6d& m) {
  Eigen::Matrix<double, 21, 1> upper;
  int k = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) upper(k++) = m(i, j);
  return upper;
}

Matrix6d FromUpperTriangle(const Eigen::Matrix<double, 21, 1>& upper) {
  Matrix6d m;
  int k = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) {
      m(i, j) = upper(k);
      m(j, i) = upper(k);
      ++k;
    }
  return m;
}

}  // namespace cmap
