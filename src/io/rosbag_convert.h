// Internal to cmap_rosbag_import: ROS 1 messages to CMAP's plain types, one message at a
// time. Includes ROS headers (C++17 only); nothing outside src/io/rosbag_*.cpp includes it.
// Every function returns a Status naming `topic` for data it cannot convert.
#pragma once

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <map>
#include <string>

#include "common/status.h"
#include "geometry/pose3.h"
#include "io/dataset.h"

namespace cmap::rosbag_import {

// Where x, y, z and the packed colour sit in one point record of a PointCloud2.
struct CloudLayout {
  int offset[3] = {0, 0, 0};
  bool is_double[3] = {false, false, false};  // float64 rather than float32
  int rgb_offset = -1;                         // -1: no colour field
};

// The layout of `cloud`'s fields. Fails when x, y or z is missing or not float32/float64
// (naming the fields the cloud has), for a big-endian cloud, or when a field does not fit in
// point_step or the data is shorter than height x row_step.
StatusOr<CloudLayout> FindCloudLayout(const sensor_msgs::PointCloud2& cloud, const std::string& topic);

// The finite points of `cloud` (all rows), in its frame; colour when layout has it.
// `*dropped` is increased by the number of points with a non-finite coordinate.
ScanCloud DecodeCloud(const sensor_msgs::PointCloud2& cloud, const CloudLayout& layout,
                      int64_t* dropped);

// The pose as a Pose3 with its quaternion renormalised; fails for a non-finite value or a
// quaternion whose norm is off 1 by more than 1e-3. `what` names the message in the error.
StatusOr<Pose3> ToPose3(const geometry_msgs::Pose& pose, const std::string& what);

// A detection: target from header.frame_id up to its first '/', pose and covariance as
// documented in rosbag_import.h (the covariance symmetrised).
StatusOr<RobotDetection> ToDetection(const geometry_msgs::PoseWithCovarianceStamped& msg,
                                     const std::string& observer, const std::string& what);

// "frame" without a leading '/' (tf's old spelling).
std::string FrameName(const std::string& frame);

// The static transforms seen so far: child frame -> (parent frame, T_parent_child).
struct StaticTransforms {
  std::map<std::string, std::pair<std::string, Pose3>> parent_of;
};

// Adds every transform of `msg` (a later one for the same child replaces the earlier).
Status AddStaticTransforms(const tf2_msgs::TFMessage& msg, const std::string& topic,
                           StaticTransforms* transforms);

// T_body_sensor composed along the chain from `sensor_frame` up to `body_frame`; with an
// empty `body_frame`, up to the chain's root, whose name is stored in `*body_frame`.
// Nothing (std::nullopt) when the chain does not reach it or `sensor_frame` has no parent.
std::optional<Pose3> ChainToBody(const StaticTransforms& transforms, const std::string& sensor_frame,
                                 std::string* body_frame);

}  // namespace cmap::rosbag_import
