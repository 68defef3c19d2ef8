// ROS 2 topic names and QoS as CMAP publishes and reads them (docs/ROS2.md). A ROS topic
// /ns/name is the DDS topic rt/ns/name; the DDS type names come from idl/ros2
// (pkg::msg::dds_::Type_). No Fast DDS type appears here.
#pragma once

#include <string>

#include "common/status.h"

namespace cmap::peers::ros2 {

// rviz2's display default: reliable, volatile, keep-last 5. tf_static: reliable,
// transient local, keep-last 1 (a late rviz2 still gets the sensor extrinsic).
struct Ros2TopicQos {
  bool transient_local = false;
  int depth = 5;
};
inline constexpr Ros2TopicQos kSensorQos{false, 5};
inline constexpr Ros2TopicQos kTfStaticQos{true, 1};

inline constexpr const char* kTfTopic = "rt/tf";
inline constexpr const char* kTfStaticTopic = "rt/tf_static";

// ok when `robot` can be a ROS namespace: a letter, then letters, digits or '_'.
Status CheckRobotNamespace(const std::string& robot);
// rt/<robot>/points (sensor_msgs/PointCloud2) and rt/<robot>/odom (nav_msgs/Odometry).
std::string PointsTopic(const std::string& robot);
std::string OdomTopic(const std::string& robot);

}  // namespace cmap::peers::ros2
