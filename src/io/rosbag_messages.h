// ROS 1 message builders shared by the bag writer (rosbag_write.cpp) and the tests' own
// small bags: a pose, a header, a point field, a static transform. Internal to the C++17
// translation units that see ROS types (cmake/CmapRos1.cmake); nothing else includes it.
#pragma once

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/PointField.h>
#include <std_msgs/Header.h>
#include <tf2_msgs/TFMessage.h>

#include <cstdint>
#include <string>

#include "geometry/pose3.h"

namespace cmap::ros1 {

inline geometry_msgs::Pose ToMsg(const Pose3& T) {
  geometry_msgs::Pose p;
  p.position.x = T.translation.x(), p.position.y = T.translation.y(), p.position.z = T.translation.z();
  p.orientation.x = T.rotation.x(), p.orientation.y = T.rotation.y();
  p.orientation.z = T.rotation.z(), p.orientation.w = T.rotation.w();
  return p;
}

inline std_msgs::Header Header(double stamp_s, const std::string& frame) {
  std_msgs::Header h;
  h.stamp = ros::Time(stamp_s);
  h.frame_id = frame;
  return h;
}

inline sensor_msgs::PointField Field(const std::string& name, uint32_t offset, uint8_t datatype) {
  sensor_msgs::PointField f;
  f.name = name, f.offset = offset, f.datatype = datatype, f.count = 1;
  return f;
}

inline tf2_msgs::TFMessage StaticTransform(const std::string& parent, const std::string& child, const Pose3& T,
                                    double stamp_s) {
  geometry_msgs::TransformStamped t;
  t.header = Header(stamp_s, parent);
  t.child_frame_id = child;
  const geometry_msgs::Pose p = ToMsg(T);
  t.transform.translation.x = p.position.x, t.transform.translation.y = p.position.y;
  t.transform.translation.z = p.position.z;
  t.transform.rotation = p.orientation;
  tf2_msgs::TFMessage msg;
  msg.transforms.push_back(t);
  return msg;
}

}  // namespace cmap::ros1
