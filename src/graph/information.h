// Checks and repairs of information matrices (inverse covariances).
//
// Every information matrix that enters a PoseGraph is checked here: finite,
// symmetric within a relative tolerance, and positive definite. Real files
// violate this (cubicle couples z with roll and pitch far beyond its
// diagonal), and an indefinite matrix lets a least-squares solver drive the
// cost negative, so nothing unchecked reaches an optimiser.
#pragma once

#include <string>

#include "common/status.h"
#include "geometry/pose3.h"

namespace cmap {

// OK when `information` is finite, symmetric (|A - A^T| <= 1e-9 max|A|) and its
// smallest eigenvalue is > 0; otherwise an INVALID_ARGUMENT naming the defect
// and, for indefinite matrices, the smallest eigenvalue.
Status CheckInformation(const Matrix6d& information);
Status CheckInformation3(const Eigen::Matrix3d& information);

struct InformationRepair {
  // Eigenvalues of each diagonal block are clamped to at least
  // `relative_floor` times that block's largest eigenvalue (and to at least
  // `absolute_floor`).
  double relative_floor = 1e-6;
  double absolute_floor = 1e-9;
};

// Keeps the translation and rotation 3x3 diagonal blocks of a symmetrised
// `information`, drops the cross blocks, and clamps non-positive eigenvalues
// of each block. The result always passes CheckInformation when the input is
// finite.
Matrix6d RepairInformation(const Matrix6d& information, const InformationRepair& options = {});

// The 21 upper-triangular entries, row-major (g2o's order), and back.
Eigen::Matrix<double, 21, 1> UpperTriangle(const Matrix6d& m);
Matrix6d FromUpperTriangle(const Eigen::Matrix<double, 21, 1>& upper);

}  // namespace cmap
