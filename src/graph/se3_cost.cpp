#include "graph/se3_cost.h"

#include <Eigen/Cholesky>

namespace cmap {
namespace {

using Matrix63 = Eigen::Matrix<double, 6, 3, Eigen::RowMajor>;
using Matrix64 = Eigen::Matrix<double, 6, 4, Eigen::RowMajor>;

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// EigenQuaternionManifold moves q to exp(delta) * q, exp(delta) ~ [delta; 1],
// so its PlusJacobian at delta = 0 is [w I - [v]x; -v^T]. This returns the
// transpose, which maps a tangent Jacobian to an ambient one.
Eigen::Matrix<double, 3, 4> PlusJacobianTransposed(const Eigen::Quaterniond& q) {
  Eigen::Matrix<double, 3, 4> pt;
  pt.leftCols<3>() = (q.w() * Eigen::Matrix3d::Identity() - Skew(q.vec())).transpose();
  pt.col(3) = -q.vec();
  return pt;
}

void WriteTangent(const Matrix63& tangent, const Eigen::Quaterniond& q, double* ambient) {
  Eigen::Map<Matrix64> J(ambient);
  J = tangent * PlusJacobianTransposed(q);
}

}  // namespace

RelativePoseCost::RelativePoseCost(const Pose3& T_i_j, const Matrix6d& information)
    : t_meas_(T_i_j.translation),
      q_meas_(T_i_j.rotation),
      sqrt_information_(information.llt().matrixU()) {}

// With d = t_j - t_i, A = (R_i R_z)^T and q_delta = q_z^-1 q_i^-1 q_j:
//   e_t = A d - R_z^T t_z,  e_r = s vec(q_delta), s = sign(w(q_delta)).
// A tangent step q <- exp(delta) q rotates by 2 delta, hence
//   de_t/dt_j = A = -de_t/dt_i,   de_t/ddelta_i = 2 A [d]x,
// and since q_z^-1 q_i^-1 [delta; 0] q_j = q_delta [R_j^T delta; 0],
//   de_r/ddelta_j = (|w| I + [e_r]x) R_j^T = -de_r/ddelta_i.
bool RelativePoseCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> t_i(parameters[0]), t_j(parameters[2]);
  const Eigen::Map<const Eigen::Quaterniond> q_i(parameters[1]), q_j(parameters[3]);
  const Eigen::Quaterniond qz_inv = q_meas_.conjugate();
  const Eigen::Quaterniond q_delta = qz_inv * (q_i.conjugate() * q_j);
  const Eigen::Vector3d d = t_j - t_i;
  const Eigen::Matrix3d A = (qz_inv * q_i.conjugate()).toRotationMatrix();
  const double s = q_delta.w() < 0.0 ? -1.0 : 1.0;  // g2o takes w >= 0
  Vector6d e;
  e.head<3>() = A * d - qz_inv * t_meas_;
  e.tail<3>() = s * q_delta.vec();
  Eigen::Map<Vector6d> r(residuals);
  r = sqrt_information_ * e;
  if (jacobians == nullptr) return true;

  const auto U_t = sqrt_information_.leftCols<3>();
  const auto U_r = sqrt_information_.rightCols<3>();
  if (jacobians[0]) Eigen::Map<Matrix63>{jacobians[0]} = -U_t * A;
  if (jacobians[2]) Eigen::Map<Matrix63>{jacobians[2]} = U_t * A;
  if (!jacobians[1] && !jacobians[3]) return true;
  const Eigen::Matrix3d B =
      (std::abs(q_delta.w()) * Eigen::Matrix3d::Identity() + Skew(e.tail<3>())) *
      q_j.toRotationMatrix().transpose();
  if (jacobians[1]) WriteTangent(U_t * (2.0 * A * Skew(d)) - U_r * B, q_i, jacobians[1]);
  if (jacobians[3]) WriteTangent(U_r * B, q_j, jacobians[3]);
  return true;
}

AbsolutePoseCost::AbsolutePoseCost(const Pose3& T_world_j, const Matrix6d& information)
    : relative_(T_world_j, information) {}

bool AbsolutePoseCost::Evaluate(double const* const* parameters, double* residuals,
                                double** jacobians) const {
  static constexpr double kOrigin[3] = {0, 0, 0};
  static constexpr double kIdentity[4] = {0, 0, 0, 1};
  const double* all[4] = {kOrigin, kIdentity, parameters[0], parameters[1]};
  if (jacobians == nullptr) return relative_.Evaluate(all, residuals, nullptr);
  double* all_jacobians[4] = {nullptr, nullptr, jacobians[0], jacobians[1]};
  return relative_.Evaluate(all, residuals, all_jacobians);
}

}  // namespace cmap
