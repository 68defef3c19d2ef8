// The one place where ROS 2 Humble's generated message types (idl/ros2) meet CMAP's plain
// types (peers/ros2/ros2_data.h). Internal to peers/ros2: nothing outside peers/ros2 and
// its tests includes this file.
//
// To-wire conversions cannot fail: the plain types are valid by construction. From-wire
// conversions check every field before anything is built, because a message comes from a
// robot's driver, a bag replayed by someone else, or any process on the domain. A failure
// is INVALID_ARGUMENT whose message starts with the reason's name, then ':' (so
// RefusalReason in common/status.h reads it), then what is wrong in numbers.
#pragma once

#include "builtin_interfaces.h"
#include "common/status.h"
#include "geometry_msgs.h"
#include "nav_msgs.h"
#include "peers/ros2/ros2_data.h"
#include "sensor_msgs.h"
#include "tf2_msgs.h"

namespace cmap::peers::ros2 {

// Seconds <-> builtin_interfaces/Time. FromRos2Time: invalid_stamp when nanosec >= 1e9.
builtin_interfaces::msg::Time ToRos2Time(double stamp_s);
StatusOr<double> FromRos2Time(const builtin_interfaces::msg::Time& stamp);

// A PointCloud2 as CMAP reads it. x, y and z must be float32 or float64; "rgb" or "rgba"
// (float32 holding packed 0x00RRGGBB bits, or uint32) gives colour; "intensity" (any
// numeric type) gives intensities; other fields are skipped. Points with a non-finite
// coordinate are left out and counted. Reasons:
//   invalid_stamp, unknown_frame (frame_id empty or not options.cloud_frame),
//   empty_cloud (width or height 0), too_many_points (over options.max_points),
//   big_endian (is_bigendian: not decoded), unknown_datatype (a field's datatype not 1..8),
//   field_outside_point (offset + size x count > point_step),
//   missing_xyz (x, y or z absent), xyz_not_float (x, y or z not float32/float64),
//   row_step_too_small (row_step < width x point_step),
//   data_length_mismatch (data.size() != row_step x height),
//   no_finite_points (every point has a non-finite coordinate).
StatusOr<StampedCloud> FromRos2(const sensor_msgs::msg::PointCloud2& cloud,
                                const Ros2InputOptions& options);
// Fields x y z float32 at 0 4 8, then "rgb" (float32, packed 0x00RRGGBB) when the cloud has
// colour, then "intensity" float32 when it has intensities; one row, is_dense true.
sensor_msgs::msg::PointCloud2 ToRos2(const StampedCloud& cloud);

// nav_msgs/Odometry: the pose only (twist and covariance are not used). Reasons:
//   invalid_stamp, unknown_frame (frame_id or child_frame_id empty or not the options'),
//   non_finite_pose, non_unit_quaternion (norm off 1 by more than the tolerance; accepted
//   ones are normalised).
StatusOr<OdometrySample> FromRos2(const nav_msgs::msg::Odometry& odometry,
                                  const Ros2InputOptions& options);
// Twist and covariances zero (ROS: unknown).
nav_msgs::msg::Odometry ToRos2(const OdometrySample& odometry);

// A detection by robot `observer` (the namespace of the topic it came on, which the message
// cannot name itself): header.frame_id names the robot seen, pose is T_observer_target,
// covariance ROS's row-major 6x6 over (x y z, rotation about x y z), CMAP's tangent order.
// Reasons:
//   invalid_stamp, unknown_frame (frame_id empty, not a ROS namespace (topics.h), or the
//   observer itself), non_finite_pose, non_unit_quaternion (as for Odometry),
//   indefinite_covariance (a value not finite, not symmetric within 1e-9 of its largest
//   magnitude, or not positive definite; ROS's all-zero "unknown" is refused too: CMAP
//   cannot weigh a measurement without one). Accepted covariances are made exactly
//   symmetric.
StatusOr<DetectionSample> FromRos2(const geometry_msgs::msg::PoseWithCovarianceStamped& detection,
                                   const std::string& observer, const Ros2InputOptions& options);
// header.frame_id = detection.target; the observer is the topic's namespace.
geometry_msgs::msg::PoseWithCovarianceStamped ToRos2(const DetectionSample& detection);

// One transform of a TFMessage. Reasons: invalid_stamp, unknown_frame (parent or child
// frame empty), non_finite_pose, non_unit_quaternion (as for Odometry; accepted ones are
// normalised).
StatusOr<FrameTransform> FromRos2(const geometry_msgs::msg::TransformStamped& transform,
                                  const Ros2InputOptions& options);

nav_msgs::msg::Path ToRos2(const StampedPath& path);
tf2_msgs::msg::TFMessage ToRos2(const std::vector<FrameTransform>& transforms);

}  // namespace cmap::peers::ros2
