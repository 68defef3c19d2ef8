// Wheel-inertial odometry simulated from ground truth, and the drift it accumulates.
//
// Model (per step k -> k+1 with ground-truth body increment dp in the body frame, distance
// ds = |dp| and yaw change dyaw):
//   yaw_odom += dyaw + yaw_bias_rad_per_m * ds + N(0, yaw_noise_rad_per_sqrt_m^2 * ds)
//   roll, pitch = ground truth + N(0, tilt_noise_rad^2)     (gravity makes them absolute)
//   p_odom   += R_odom_k * ((1 + scale_error) * dp + N(0, translation_noise_m_per_sqrt_m^2 ds I))
// so odometry drifts in yaw and scale as real rovers do, while tilt errors stay bounded.
// The odometry frame is gravity-aligned at the start: T_world_odom = [Rz(yaw_0), p_0].
// Pure functions; the Rng is the only state and is passed in.
#pragma once

#include <string>
#include <vector>

#include "io/trajectory_io.h"
#include "simulation/random.h"

namespace cmap::sim {

struct OdometryNoiseOptions {
  double scale_error = 0.01;                      // fractional distance error (0.01 = +1 %)
  double yaw_bias_rad_per_m = 0.0002;             // heading drift per metre driven
  double yaw_noise_rad_per_sqrt_m = 0.001;        // heading random walk
  double translation_noise_m_per_sqrt_m = 0.005;  // position random walk per axis
  double tilt_noise_rad = 0.002;                  // white roll/pitch error
  bool IsValid(std::string* error) const;
};

struct OdometryResult {
  Pose3 T_world_odom;
  Trajectory odometry;  // T_odom_body at the ground-truth stamps
};

// Integrates noisy odometry along `groundtruth` (T_world_body, at least one pose).
OdometryResult SimulateOdometry(const Trajectory& groundtruth, const OdometryNoiseOptions& noise,
                                Rng& rng);

// Distance driven along a trajectory (metres).
double PathLength(const Trajectory& trajectory);

// KITTI-style relative translation drift in percent: for every start pose and every segment
// length L in `segment_lengths_m` that fits, the translation error of the odometry's relative
// pose over the next L metres, divided by L, averaged (lengths sorted ascending). `estimate`
// is T_odom_body (any fixed
// frame), aligned index by index with `groundtruth`. NaN if no segment fits.
double RelativeDriftPercent(const Trajectory& groundtruth, const Trajectory& estimate,
                            const std::vector<double>& segment_lengths_m);

// The ZYX yaw of a rotation (radians).
double YawOf(const Eigen::Quaterniond& q);

}  // namespace cmap::sim
