// Synthetic robot pairs with known inliers for the outliers/ tests: true
// trajectories, odometry and separators drawn from their stated covariances,
// and random outliers.
#pragma once

#include <Eigen/Cholesky>
#include <random>
#include <vector>

#include "geometry/pose3.h"
#include "geometry/so3.h"
#include "graph/key.h"
#include "graph/pose_graph.h"

namespace cmap::outliers::testing {

// g2o information for a tangent covariance diag(sigma_t^2 I, sigma_r^2 I):
// g2o's rotation error is half the angle (outliers/segments.h).
inline Matrix6d G2oInformation(double sigma_t, double sigma_r) {
  Vector6d var;
  var << Eigen::Vector3d::Constant(sigma_t * sigma_t), Eigen::Vector3d::Constant(0.25 * sigma_r * sigma_r);
  return var.cwiseInverse().asDiagonal();
}

inline Vector6d Sample(const Matrix6d& covariance, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d x;
  for (int i = 0; i < 6; ++i) x(i) = n(rng);
  return Eigen::LLT<Matrix6d>(covariance).matrixL() * x;
}

inline Pose3 RandomPose(std::mt19937& rng, double extent_m) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  return Pose3(q.normalized(), Eigen::Vector3d(u(rng), u(rng), u(rng)) * extent_m);
}

struct SyntheticRobot {
  RobotId robot = 0;
  std::vector<Pose3> T_world_true;  // in the shared world frame
  PoseGraph graph;                  // poses from composed odometry, own start at the origin
};

struct Noise {
  double odometry_t = 0.05, odometry_r = 0.01;
  double separator_t = 0.1, separator_r = 0.01;
};

inline Matrix6d TangentCovariance(double sigma_t, double sigma_r) {
  Vector6d var;
  var << Eigen::Vector3d::Constant(sigma_t * sigma_t), Eigen::Vector3d::Constant(sigma_r * sigma_r);
  return var.asDiagonal();
}

// A random walk of `n` poses (1 m steps, turns of up to ~0.4 rad) starting at
// `start`, with noisy odometry and the graph at composed odometry.
inline SyntheticRobot MakeRobot(RobotId robot, int n, const Pose3& start, const Noise& noise,
                                std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SyntheticRobot r;
  r.robot = robot;
  r.T_world_true.push_back(start);
  for (int k = 1; k < n; ++k) {
    Vector6d step;
    step << 1.0, 0.3 * u(rng), 0.2 * u(rng), 0.1 * u(rng), 0.1 * u(rng), 0.4 * u(rng);
    r.T_world_true.push_back(r.T_world_true.back() * ExpSE3(step));
  }
  const Matrix6d cov = TangentCovariance(noise.odometry_t, noise.odometry_r);
  Pose3 T_odom = Pose3::Identity();
  (void)r.graph.AddPose(MakeKey(robot, 0), T_odom);
  for (int k = 1; k < n; ++k) {
    const Pose3 truth = r.T_world_true[k - 1].Inverse() * r.T_world_true[k];
    PoseConstraint c;
    c.from = MakeKey(robot, k - 1);
    c.to = MakeKey(robot, k);
    c.T_from_to = truth * ExpSE3(Sample(cov, rng));
    c.information = G2oInformation(noise.odometry_t, noise.odometry_r);
    c.kind = ConstraintKind::kOdometry;
    T_odom = T_odom * c.T_from_to;
    (void)r.graph.AddPose(c.to, T_odom);
    (void)r.graph.AddConstraint(c);
  }
  return r;
}

// A separator from a's vertex i to b's vertex k: the truth with noise, or a
// random pose (an outlier) when `outlier`.
inline PoseConstraint MakeSeparator(const SyntheticRobot& a, int i, const SyntheticRobot& b, int k,
                                    bool outlier, const Noise& noise, std::mt19937& rng) {
  PoseConstraint c;
  c.from = MakeKey(a.robot, i);
  c.to = MakeKey(b.robot, k);
  const Pose3 truth = a.T_world_true[i].Inverse() * b.T_world_true[k];
  c.T_from_to = outlier ? RandomPose(rng, 5.0)
                        : truth * ExpSE3(Sample(TangentCovariance(noise.separator_t, noise.separator_r), rng));
  c.information = G2oInformation(noise.separator_t, noise.separator_r);
  c.kind = a.robot == b.robot ? ConstraintKind::kLoopClosure : ConstraintKind::kSeparator;
  return c;
}

// The same measurement held the other way round: to -> from, with the
// information of the inverse in g2o's convention (Ad in the tangent, the
// half-angle scaling D = diag(I, I/2) on both sides).
inline PoseConstraint Reversed(const PoseConstraint& c) {
  Matrix6d d = Matrix6d::Identity();
  d.bottomRightCorner<3, 3>() *= 0.5;
  const Matrix6d cov_tangent = d.inverse() * c.information.inverse() * d.inverse();
  const Matrix6d ad = Adjoint(c.T_from_to);
  const Matrix6d cov_reversed = ad * cov_tangent * ad.transpose();
  PoseConstraint r = c;
  std::swap(r.from, r.to);
  r.T_from_to = c.T_from_to.Inverse();
  const Matrix6d info = (d * cov_reversed * d).inverse();
  r.information = 0.5 * (info + info.transpose());
  return r;
}

}  // namespace cmap::outliers::testing
