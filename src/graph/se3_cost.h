// Ceres cost functions for g2o's EdgeSE3 error (se3_error.h) with analytic
// Jacobians, for the pose-graph solver.
//
// Parameter blocks are a translation (3, metres, world frame) and a unit
// quaternion (4, Eigen order x, y, z, w) per pose, the quaternion on
// ceres::EigenQuaternionManifold. The residual is sqrt_information * e with
// U^T U = information, so its squared norm is the constraint's g2o chi2.
//
// The quaternion Jacobians are exact only along the manifold: they are the
// tangent Jacobian times the transpose of EigenQuaternionManifold's
// PlusJacobian (whose columns are orthonormal at a unit quaternion), so
// J * PlusJacobian is the true derivative and the component normal to the
// unit sphere is zero. Use these costs only with EigenQuaternionManifold on
// the quaternion blocks; ceres::GradientChecker with that manifold verifies
// them (tests/graph/se3_cost_test.cpp).
//
// Stateless after construction; Evaluate is safe to call from several threads.
#pragma once

#include <ceres/sized_cost_function.h>

#include "geometry/pose3.h"

namespace cmap {

// A relative constraint T_i_j between poses i and j.
// Parameters: t_i, q_i, t_j, q_j.
class RelativePoseCost final : public ceres::SizedCostFunction<6, 3, 4, 3, 4> {
 public:
  RelativePoseCost(const Pose3& T_i_j, const Matrix6d& information);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d t_meas_;
  Eigen::Quaterniond q_meas_;
  Matrix6d sqrt_information_;  // U with U^T U = information
};

// The same error from the fixed ENU base node at the identity, measuring
// T_world_j directly. Parameters: t_j, q_j.
class AbsolutePoseCost final : public ceres::SizedCostFunction<6, 3, 4> {
 public:
  AbsolutePoseCost(const Pose3& T_world_j, const Matrix6d& information);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  RelativePoseCost relative_;
};

}  // namespace cmap
