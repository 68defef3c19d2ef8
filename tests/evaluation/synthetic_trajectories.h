// Hand-computable trajectories for the evaluation tests.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>

#include "io/trajectory_io.h"

namespace cmap::testing {

constexpr double kDegToRad = std::numbers::pi / 180.0;

inline Eigen::Quaterniond AxisRotation(double angle_rad, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, axis.normalized()));
}

// n poses, pose i at stamp t0_s + i * dt_s given by pose_at(i).
inline Trajectory MakeTrajectory(int n, const std::function<Pose3(int)>& pose_at,
                                 double dt_s = 0.1, double t0_s = 100.0) {
  Trajectory trajectory;
  for (int i = 0; i < n; ++i) trajectory.push_back({t0_s + i * dt_s, pose_at(i)});
  return trajectory;
}

// 1 m steps along x, no rotation: pose i is at (i, 0, 0).
inline Trajectory StraightLine(int n) {
  return MakeTrajectory(n, [](int i) { return Pose3(Eigen::Quaterniond::Identity(),
                                                    Eigen::Vector3d(i, 0, 0)); });
}

// A non-planar, turning path with changing attitude, so that alignment and
// rotation errors are fully determined.
inline Trajectory Corkscrew(int n) {
  return MakeTrajectory(n, [](int i) {
    const double a = 0.2 * i;
    const Eigen::Quaterniond q = AxisRotation(a, Eigen::Vector3d::UnitZ()) *
                                 AxisRotation(0.3 * std::sin(a), Eigen::Vector3d::UnitX());
    return Pose3(q, Eigen::Vector3d(5.0 * std::cos(a), 5.0 * std::sin(a), 0.5 * a));
  });
}

inline Trajectory Stamps(std::initializer_list<double> stamps_s) {
  Trajectory trajectory;
  for (double t : stamps_s) trajectory.push_back({t, Pose3::Identity()});
  return trajectory;
}

}  // namespace cmap::testing
