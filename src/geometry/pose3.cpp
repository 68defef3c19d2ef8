#include "geometry/pose3.h"

#include <cmath>

#include "geometry/so3.h"

namespace cmap {
namespace {

// Left Jacobian of SO(3): the V in t = V(phi) rho.
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi) {
  const double theta2 = phi.squaredNorm();
  const Eigen::Matrix3d W = Hat(phi);
  double b, c;  // V = I + b W + c W^2
  if (theta2 < 1e-12) {
    b = 0.5 - theta2 / 24.0;
    c = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    const double theta = std::sqrt(theta2);
    b = (1.0 - std::cos(theta)) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  return Eigen::Matrix3d::Identity() + b * W + c * W * W;
}

}  // namespace

Pose3 Pose3::FromMatrix(const Eigen::Matrix4d& T) {
  return Pose3(Eigen::Matrix3d(T.block<3, 3>(0, 0)), Eigen::Vector3d(T.block<3, 1>(0, 3)));
}

Eigen::Matrix4d Pose3::Matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = R();
  T.block<3, 1>(0, 3) = translation;
  return T;
}

Eigen::Isometry3d Pose3::Isometry() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R();
  T.translation() = translation;
  return T;
}

Pose3 Pose3::Inverse() const {
  const Eigen::Quaterniond q_inv = rotation.conjugate();
  return Pose3(q_inv, -(q_inv * translation));
}

bool Pose3::IsValid(double tolerance) const {
  return rotation.coeffs().allFinite() && translation.allFinite() &&
         std::abs(rotation.norm() - 1.0) <= tolerance;
}

Pose3 Pose3::Normalized() const { return Pose3(rotation.normalized(), translation); }

Pose3 operator*(const Pose3& T_a_b, const Pose3& T_b_c) {
  return Pose3((T_a_b.rotation * T_b_c.rotation).normalized(),
               T_a_b.translation + T_a_b.rotation * T_b_c.translation);
}

Eigen::Vector3d operator*(const Pose3& T_a_b, const Eigen::Vector3d& p_b) {
  return T_a_b.rotation * p_b + T_a_b.translation;
}

Pose3 ExpSE3(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return Pose3(Eigen::Matrix3d(ExpSO3(phi)), Eigen::Vector3d(LeftJacobianSO3(phi) * rho));
}

Vector6d LogSE3(const Pose3& T) {
  const Eigen::Vector3d phi = LogSO3(T.R());
  Vector6d xi;
  xi.head<3>() = LeftJacobianSO3(phi).inverse() * T.translation;
  xi.tail<3>() = phi;
  return xi;
}

Matrix6d Adjoint(const Pose3& T) {
  const Eigen::Matrix3d R = T.R();
  Matrix6d ad = Matrix6d::Zero();
  ad.block<3, 3>(0, 0) = R;
  ad.block<3, 3>(0, 3) = Hat(T.translation) * R;
  ad.block<3, 3>(3, 3) = R;
  return ad;
}

double TranslationDistance(const Pose3& a, const Pose3& b) {
  return (a.translation - b.translation).norm();
}

double RotationAngle(const Pose3& a, const Pose3& b) {
  return a.rotation.angularDistance(b.rotation);
}

}  // namespace cmap
