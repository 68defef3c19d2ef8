// Pose3: a rigid transform in SE(3), stored as unit quaternion + translation.
//
// Naming convention (docs/TERMINOLOGY.md): a Pose3 called T_a_b maps points
// expressed in frame b into frame a, p_a = T_a_b * p_b, and composes as
// T_a_c = T_a_b * T_b_c. Translations are in metres.
//
// Tangent vectors are 6-vectors ordered [translation; rotation], the order of
// g2o's information matrices, so covariances and information matrices need
// no permutation on the way in or out.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cmap {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct Pose3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Pose3() = default;
  Pose3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : rotation(q), translation(t) {}
  Pose3(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) : rotation(R), translation(t) {}

  static Pose3 Identity() { return {}; }
  static Pose3 FromMatrix(const Eigen::Matrix4d& T);

  Eigen::Matrix3d R() const { return rotation.toRotationMatrix(); }
  Eigen::Matrix4d Matrix() const;
  Eigen::Isometry3d Isometry() const;
  Pose3 Inverse() const;
  // True when every coefficient is finite and the quaternion has unit norm
  // within `tolerance`.
  bool IsValid(double tolerance = 1e-6) const;
  // The same pose with its quaternion renormalised.
  Pose3 Normalized() const;
};

Pose3 operator*(const Pose3& T_a_b, const Pose3& T_b_c);
Eigen::Vector3d operator*(const Pose3& T_a_b, const Eigen::Vector3d& p_b);

// exp of a twist xi = [rho; phi]: rotation ExpSO3(phi), translation V(phi) rho.
Pose3 ExpSE3(const Vector6d& xi);
// Inverse of ExpSE3.
Vector6d LogSE3(const Pose3& T);

// The adjoint of T in [translation; rotation] order, such that
// T * ExpSE3(xi) * T^-1 == ExpSE3(Adjoint(T) * xi).
Matrix6d Adjoint(const Pose3& T);

// Translation distance (m) and rotation angle (rad) between two poses.
double TranslationDistance(const Pose3& a, const Pose3& b);
double RotationAngle(const Pose3& a, const Pose3& b);

}  // namespace cmap
