// The g2o EdgeSE3 error, templated on the scalar so the same code gives the
// reported chi2 (double) and the Ceres residual (ceres::Jet).
//
// For a constraint i -> j with measurement Z = T_i_j:
//   delta = Z^-1 * (T_world_i^-1 * T_world_j)
//   e     = [translation(delta); vec(q(delta)) with q.w >= 0]
//   chi2  = e^T * information * e
// which is g2o's EdgeSE3::computeError followed by toVectorMQT. Reporting the
// same quantity lets every chi2 CMAP prints compare one-to-one with g2o.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cmap {

// q_* point at 4 coefficients in Eigen order (x, y, z, w); t_* at 3.
template <typename T>
Eigen::Matrix<T, 6, 1> G2oSe3Error(const T* t_i, const T* q_i, const T* t_j, const T* q_j,
                                    const Eigen::Vector3d& t_meas,
                                    const Eigen::Quaterniond& q_meas) {
  const Eigen::Map<const Eigen::Matrix<T, 3, 1>> ti(t_i), tj(t_j);
  const Eigen::Map<const Eigen::Quaternion<T>> qi(q_i), qj(q_j);
  const Eigen::Quaternion<T> qi_inv = qi.conjugate();
  const Eigen::Quaternion<T> q_ij = qi_inv * qj;
  const Eigen::Matrix<T, 3, 1> t_ij = qi_inv * (tj - ti);
  const Eigen::Quaternion<T> qz_inv = q_meas.conjugate().template cast<T>();
  const Eigen::Quaternion<T> q_delta = qz_inv * q_ij;
  const Eigen::Matrix<T, 3, 1> t_delta = qz_inv * (t_ij - t_meas.template cast<T>());
  Eigen::Matrix<T, 6, 1> e;
  e.template head<3>() = t_delta;
  // g2o normalises the quaternion to w >= 0 before taking its vector part.
  if (q_delta.w() < T(0)) {
    e.template tail<3>() = -q_delta.vec();
  } else {
    e.template tail<3>() = q_delta.vec();
  }
  return e;
}

}  // namespace cmap
