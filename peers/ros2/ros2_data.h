// CMAP's plain side of ROS 2 topics (docs/ROS2.md): what peers/ros2 turns a robot's ROS 2
// messages into and what it publishes from. No DDS or generated type appears here; the
// conversions to and from ROS 2 Humble messages are all in peers/ros2/conversions.cpp.
//
// Stamps are seconds on the publisher's clock (builtin_interfaces/Time on the wire: whole
// seconds and nanoseconds); frames are ROS frame ids ("reu1/odom"); poses follow T_a_b
// (maps b into a, docs/TERMINOLOGY.md), metres.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geometry/pose3.h"
#include "io/dataset.h"
#include "io/trajectory_io.h"

namespace cmap::peers::ros2 {

// One point cloud of a sensor (sensor_msgs/PointCloud2), its finite points only.
struct StampedCloud {
  double stamp_s = 0.0;
  std::string frame_id;                 // the sensor frame the points are in
  ScanCloud cloud_in_sensor;            // xyz, and rgb when the message had rgb/rgba
  std::vector<float> intensity;         // empty, or one per point when it had "intensity"
  std::int64_t non_finite_dropped = 0;  // points with a NaN or infinite coordinate, left out
};

// One odometry sample (nav_msgs/Odometry): the body's pose in the odometry frame.
struct OdometrySample {
  double stamp_s = 0.0;
  std::string odom_frame;  // header.frame_id
  std::string body_frame;  // child_frame_id
  Pose3 T_odom_body;
};

// One transform (geometry_msgs/TransformStamped): T_parent_child.
struct FrameTransform {
  double stamp_s = 0.0;
  std::string parent_frame;
  std::string child_frame;
  Pose3 T_parent_child;
};

// One robot seeing another (geometry_msgs/PoseWithCovarianceStamped on
// rt/<observer>/detections): the target's body in the observer's body frame, at the
// observer's stamp. As RobotDetection (io/dataset.h): covariance of the tangent
// [translation; rotation] of T_observer_target, m^2 and rad^2, symmetric positive definite.
struct DetectionSample {
  double stamp_s = 0.0;
  std::string observer;  // robot names (ROS namespaces), not frame ids
  std::string target;
  Pose3 T_observer_target;
  Matrix6d covariance = Matrix6d::Identity();
};

// A trajectory to show (nav_msgs/Path): poses T_frame_body at their own stamps.
struct StampedPath {
  double stamp_s = 0.0;
  std::string frame_id;
  Trajectory poses;  // StampedPose::T_world_body read as T_<frame_id>_body
};

// What an incoming message must agree with. Empty frames accept any frame id.
struct Ros2InputOptions {
  std::string cloud_frame;  // the sensor's frame id
  std::string odom_frame;
  std::string body_frame;
  // Larger clouds are refused before anything is copied (too_many_points).
  std::int64_t max_points = 4'000'000;
  // How far a quaternion's norm may be from 1 before the pose is refused.
  double quaternion_norm_tolerance = 1e-3;
};

}  // namespace cmap::peers::ros2
