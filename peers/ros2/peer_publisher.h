// PeerPublisher: what a running cmap-peer shows a ROS 2 system (docs/ROS2.md), turned on by
// its config (`ros2: {enabled: true}`, off by default): its optimised trajectory on
// rt/<robot>/path (nav_msgs/Path in the map frame; reliable, volatile, keep-last 5) and the
// map -> <robot>/odom transform on rt/tf (reliable, volatile, keep-last 100), as a SLAM node
// gives it, so rviz2 with fixed frame "map" draws every robot's path and its odometry-frame
// data in place; and, when asked, the team map as two PointCloud2 (reliable, transient local,
// keep-last 1).
//
// Owns its DDS participant ("cmap-peer-ros2/<robot>"), apart from the peer's own
// DdsTransport. Writes are asynchronous. Not thread-safe: the peer's loop calls it.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "common/status.h"
#include "peers/ros2/ros2_data.h"
#include "peers/ros2/topics.h"

namespace cmap::peers::ros2 {

// What a peer publishes at one moment.
struct PeerRos2Outputs {
  StampedPath path;                          // poses T_map_body at their vertex stamps
  std::optional<FrameTransform> T_map_odom;  // absent without odometry (a g2o team)
};

// The map -> odom transform: T_map_odom = T_map_body * T_odom_body^-1, both at one stamp
// (the newest optimised vertex's), stamped with it.
FrameTransform MapToOdom(double stamp_s, const std::string& odom_frame, const Pose3& T_map_body,
                         const Pose3& T_odom_body);

class PeerPublisher {
 public:
  // Fails when `robot` is not a ROS namespace (topics.h) or Fast DDS refuses the
  // participant or a writer.
  static StatusOr<std::unique_ptr<PeerPublisher>> Create(const std::string& robot,
                                                         const Ros2DdsOptions& options);
  ~PeerPublisher();
  PeerPublisher(const PeerPublisher&) = delete;
  PeerPublisher& operator=(const PeerPublisher&) = delete;

  // Writes the path, and the transform when there is one; INTERNAL when a write is refused.
  Status Publish(const PeerRos2Outputs& outputs);
  // Writes the team map's clouds (topics.h: MapCloudTopic, ElevationCloudTopic; frame
  // "map"); INTERNAL when a write is refused.
  Status PublishMap(const StampedCloud& team_cloud, const StampedCloud& elevation_cloud);
  // Writes `other`'s path on TeamPathTopic(robot, other) (its writer made on first use);
  // INVALID_ARGUMENT when `other` is no ROS namespace, INTERNAL when Fast DDS refuses.
  Status PublishTeamPath(const std::string& other, const StampedPath& path);

 private:
  struct Impl;
  explicit PeerPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace cmap::peers::ros2
