// ROS 2 topic names and QoS as CMAP publishes and reads them (docs/ROS2.md). A ROS topic
// /ns/name is the DDS topic rt/ns/name; the DDS type names come from idl/ros2
// (pkg::msg::dds_::Type_). No Fast DDS type appears here.
#pragma once

#include <string>

#include "common/status.h"

namespace cmap::peers::ros2 {

// How a ROS 2 participant of CMAP joins the domain.
struct Ros2DdsOptions {
  int domain_id = 0;  // 0..232 (ROS_DOMAIN_ID), as DdsOptions::domain_id
  // true: UDPv4 on 127.0.0.1 only (tests, one host); false: Fast DDS's builtin transports
  // (shared memory and UDPv4), as ROS 2 nodes use by default.
  bool loopback_only = false;
};

// rviz2's display default: reliable, volatile, keep-last 5. tf_static: reliable,
// transient local, keep-last 1 (a late rviz2 still gets the sensor extrinsic).
struct Ros2TopicQos {
  bool transient_local = false;
  int depth = 5;
  // Best effort instead of reliable: what ROS 2's SensorDataQoS (many lidar and odometry
  // drivers) publishes. A best-effort reader matches both kinds of writer; a reliable one
  // only reliable writers.
  bool best_effort = false;
};
inline constexpr Ros2TopicQos kSensorQos{false, 5};
// cmap replay's sensor writers: the same, but keep-last 100. Played faster than real
// time, an asynchronous keep-last-5 writer replaced clouds it had not sent yet, and a
// cloud lost is a vertex lost; the depth takes no part in matching readers.
inline constexpr Ros2TopicQos kReplaySensorQos{false, 100};
inline constexpr Ros2TopicQos kTfStaticQos{true, 1};
// rt/tf as tf2's broadcasters publish it: reliable, volatile, keep-last 100.
inline constexpr Ros2TopicQos kTfQos{false, 100};
// The map clouds: reliable, transient local, keep-last 1, as map servers publish (a late
// rviz2 gets the newest map; a volatile reader matches too).
inline constexpr Ros2TopicQos kMapQos{true, 1};
// Detections: the sensor topics' QoS, deeper, since a robot may see several others at once
// and a detection lost is a loop closure lost.
inline constexpr Ros2TopicQos kDetectionQos{false, 50};

inline constexpr const char* kTfTopic = "rt/tf";
inline constexpr const char* kTfStaticTopic = "rt/tf_static";

// ok when `robot` can be a ROS namespace: a letter, then letters, digits or '_'.
Status CheckRobotNamespace(const std::string& robot);
// rt/<robot>/points (sensor_msgs/PointCloud2) and rt/<robot>/odom (nav_msgs/Odometry).
std::string PointsTopic(const std::string& robot);
std::string OdomTopic(const std::string& robot);
// rt/<robot>/detections (geometry_msgs/PoseWithCovarianceStamped): other robots that
// <robot> saw, header.frame_id naming the robot seen.
std::string DetectionsTopic(const std::string& robot);
// rt/<robot>/path (nav_msgs/Path): a peer's optimised trajectory in the map frame.
std::string PathTopic(const std::string& robot);
// rt/<robot>/map_cloud and rt/<robot>/elevation_cloud (sensor_msgs/PointCloud2): the team
// map as that peer built it, in the map frame: voxel centroids coloured by robot, and one
// point per elevation cell at its height, coloured by height.
std::string MapCloudTopic(const std::string& robot);
// rt/<robot>/team/<other>/path (nav_msgs/Path): another robot's trajectory as `robot`'s
// peer last received it, in the map frame.
std::string TeamPathTopic(const std::string& robot, const std::string& other);
std::string ElevationCloudTopic(const std::string& robot);

// The frame peers' outputs are in (the team's world frame), as SLAM nodes name it.
inline constexpr const char* kMapFrame = "map";

}  // namespace cmap::peers::ros2
